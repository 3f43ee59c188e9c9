//! The files of one run's log: how segment `n` is named ([`segment_path`]) and the writer
//! side's one open MCAP file at a time, rolled over as the inputs reach the next segment.

use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::error::RunLogError;
use super::format::{CHUNK_BYTES, PROFILE};
use super::meta::RunMeta;
use super::schema::{POSE_SCHEMA, channels, schema_of};

/// The file of segment `n` of the log whose first file is `base`: `base` itself for 0, else
/// `run-N.mcap` beside it (`base` `OUT/run.mcap` gives `OUT/run-1.mcap`, `OUT/run-2.mcap`, ...).
pub fn segment_path(base: &Path, n: u32) -> PathBuf {
    if n == 0 {
        return base.to_path_buf();
    }
    let stem = base.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    base.with_file_name(format!("{stem}-{n}.mcap"))
}

/// Every file beside `base` named as one of its later segments (`run-N.mcap`), in no order.
pub(super) fn later_segments(base: &Path) -> Vec<PathBuf> {
    let stem = base.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    let dir = match base.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .and_then(|n| {
                    n.strip_prefix(stem)?
                        .strip_prefix('-')?
                        .strip_suffix(".mcap")
                })
                .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
        })
        .collect()
}

/// The files of one run's log as the writer thread keeps them: one open MCAP writer at a time,
/// closed (its summary written, its chunk index freed) when the inputs reach the next
/// segment's first tick.
pub(super) struct Segments {
    base: PathBuf,
    meta: RunMeta,
    index: u32,
    next_first_tick: u64,
    writer: mcap::Writer<BufWriter<std::fs::File>>,
    ids: BTreeMap<&'static str, u16>,
    seq: BTreeMap<u16, u32>,
}

impl Segments {
    /// Creates segment 0 at `base` and removes every later segment a previous run left there.
    pub(super) fn create(base: &Path, meta: &RunMeta) -> Result<Self, RunLogError> {
        for p in later_segments(base) {
            std::fs::remove_file(&p).map_err(|source| RunLogError::Io { path: p, source })?;
        }
        let (writer, ids) = Self::open(&segment_path(base, 0), meta, 0, 0)?;
        Ok(Segments {
            base: base.to_path_buf(),
            meta: meta.clone(),
            index: 0,
            next_first_tick: meta.segment_ticks,
            writer,
            ids,
            seq: BTreeMap::new(),
        })
    }

    /// Opens one file: header, metadata (the whole run's, and this segment's number and first
    /// tick), schemas and channels.
    #[allow(clippy::type_complexity)]
    fn open(
        path: &Path,
        meta: &RunMeta,
        segment: u32,
        first_tick: u64,
    ) -> Result<
        (
            mcap::Writer<BufWriter<std::fs::File>>,
            BTreeMap<&'static str, u16>,
        ),
        RunLogError,
    > {
        let wr = |source| RunLogError::Write {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::create(path).map_err(|source| RunLogError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut w = mcap::WriteOptions::new()
            .profile(PROFILE)
            .library(format!("rollout {}", env!("CARGO_PKG_VERSION")))
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_BYTES))
            .create(BufWriter::new(file))
            .map_err(wr)?;
        for (name, metadata) in meta.records(segment, first_tick) {
            w.write_metadata(&mcap::records::Metadata { name, metadata })
                .map_err(wr)?;
        }
        let mut ids = BTreeMap::new();
        for (topic, schema_name, sample) in channels() {
            let schema = match sample {
                Some(v) => schema_of(&v, Some(schema_name)).to_string(),
                None => POSE_SCHEMA.to_string(),
            };
            let sid = w
                .add_schema(schema_name, "jsonschema", schema.as_bytes())
                .map_err(wr)?;
            let cid = w
                .add_channel(sid, topic, "json", &BTreeMap::new())
                .map_err(wr)?;
            ids.insert(topic, cid);
        }
        Ok((w, ids))
    }

    fn path(&self) -> PathBuf {
        segment_path(&self.base, self.index)
    }

    /// Closes the open file and opens the next if the inputs of `tick` belong to a later
    /// segment (a file holds the inputs of `segment_ticks` ticks; the other channels go to the
    /// file open when they are written).
    pub(super) fn roll(&mut self, tick: u64) -> Result<(), RunLogError> {
        if tick < self.next_first_tick {
            return Ok(());
        }
        let path = self.path();
        self.writer
            .finish()
            .map_err(|source| RunLogError::Write { path, source })?;
        self.index += 1;
        let first = tick - tick % self.meta.segment_ticks;
        self.next_first_tick = first + self.meta.segment_ticks;
        let (writer, ids) = Self::open(&self.path(), &self.meta, self.index, first)?;
        // The old writer (and its index of every chunk) is dropped here.
        self.writer = writer;
        self.ids = ids;
        Ok(())
    }

    pub(super) fn put(
        &mut self,
        topic: &str,
        t_ns: u64,
        pub_ns: u64,
        v: &[u8],
    ) -> Result<(), RunLogError> {
        let channel_id = self.ids[topic];
        let s = self.seq.entry(channel_id).or_insert(0);
        *s = s.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: *s,
            log_time: t_ns,
            publish_time: pub_ns,
        };
        self.writer
            .write_to_known_channel(&header, v)
            .map_err(|source| RunLogError::Write {
                path: self.path(),
                source,
            })
    }

    pub(super) fn finish(mut self) -> Result<(), RunLogError> {
        let path = self.path();
        self.writer
            .finish()
            .map_err(|source| RunLogError::Write { path, source })?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_n_of_a_log_is_its_stem_dash_n_beside_it() {
        let base = Path::new("out/a/run.mcap");
        assert_eq!(segment_path(base, 0), base);
        assert_eq!(segment_path(base, 1), Path::new("out/a/run-1.mcap"));
        assert_eq!(segment_path(base, 12), Path::new("out/a/run-12.mcap"));
        assert_eq!(segment_path(Path::new("b.mcap"), 3), Path::new("b-3.mcap"));
    }

    #[test]
    fn only_files_named_as_later_segments_are_taken_for_them() {
        let d = std::env::temp_dir().join(format!("rollout-segments-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        for name in [
            "run.mcap",
            "run-1.mcap",
            "run-12.mcap",
            "run-x.mcap",
            "run-.mcap",
            "run-1.mcap.bak",
            "run-2.txt",
            "run1.mcap",
            "other-3.mcap",
        ] {
            std::fs::write(d.join(name), b"").unwrap();
        }
        let mut found = later_segments(&d.join("run.mcap"));
        found.sort();
        assert_eq!(found, [d.join("run-1.mcap"), d.join("run-12.mcap")]);
        let _ = std::fs::remove_dir_all(&d);
    }
}
