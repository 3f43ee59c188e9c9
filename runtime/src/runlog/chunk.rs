//! The check of a file's chunks before the MCAP reader trusts them: sizes against what this
//! writer writes, then decompressed into at most that much and the CRC compared.

use std::path::Path;

use super::error::RunLogError;
use super::format::CHUNK_BYTES;

/// The most uncompressed bytes a chunk of this writer holds (a chunk closes once it passes
/// [`CHUNK_BYTES`], so by less than one message): a larger claim is a damaged header.
const MAX_CHUNK_UNCOMPRESSED: u64 = 16 * CHUNK_BYTES;

/// Checks every chunk of a file whole before the mcap reader decompresses it: its size
/// against what this writer writes, then decompressed into at most that much and its CRC
/// compared. The reader trusts the lengths inside a chunk while it decompresses, so a damaged
/// one would have it ask for exabytes (and abort) before any CRC is checked.
pub(super) fn check_chunks(p: &Path, bytes: &[u8], ends_whole: bool) -> Result<(), RunLogError> {
    let corrupt = |problem: String| RunLogError::corrupt(p, problem);
    let opts = enumset::EnumSet::only(mcap::read::Options::IgnoreEndMagic);
    for r in mcap::read::LinearReader::new_with_options(bytes, opts)
        .map_err(|e| corrupt(e.to_string()))?
    {
        match r {
            Ok(mcap::records::Record::Chunk { header, data }) => {
                if header.uncompressed_size > MAX_CHUNK_UNCOMPRESSED
                    || header.compressed_size != data.len() as u64
                    || !matches!(header.compression.as_str(), "zstd" | "")
                {
                    return Err(corrupt(format!(
                        "a chunk's header is damaged ({} bytes compressed of {} claimed, {} uncompressed claimed, compression {:?}; this writer's chunks hold at most {MAX_CHUNK_UNCOMPRESSED})",
                        data.len(),
                        header.compressed_size,
                        header.uncompressed_size,
                        header.compression
                    )));
                }
                let raw = if header.compression.is_empty() {
                    data.to_vec()
                } else {
                    zstd::bulk::decompress(&data, header.uncompressed_size as usize)
                        .map_err(|e| corrupt(format!("a chunk does not decompress: {e}")))?
                };
                if raw.len() as u64 != header.uncompressed_size
                    || (header.uncompressed_crc != 0
                        && crc32fast::hash(&raw) != header.uncompressed_crc)
                {
                    return Err(corrupt(format!(
                        "a chunk's content is damaged ({} bytes, {} claimed; CRC {:08x}, {:08x} claimed)",
                        raw.len(),
                        header.uncompressed_size,
                        crc32fast::hash(&raw),
                        header.uncompressed_crc
                    )));
                }
            }
            Ok(_) => {}
            Err(mcap::McapError::UnexpectedEof) if !ends_whole => break,
            Err(e) => return Err(corrupt(e.to_string())),
        }
    }
    Ok(())
}
