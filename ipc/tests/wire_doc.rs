//! `docs/wire.md` shows the minimal Rust pilot as it is: its code block is the example file.

#[test]
fn the_ten_minute_rust_pilot_in_wire_md_is_the_example_that_is_built() {
    let doc = include_str!("../../docs/wire.md");
    let example = include_str!("../examples/minimal_pilot.rs");
    let start = doc
        .find("### Write a pilot in 10 minutes: Rust")
        .expect("the section exists");
    let block = &doc[start..];
    let open = block.find("```rust\n").expect("a rust code block") + "```rust\n".len();
    // The example's own doc fences are `//! ```` lines; the block ends at a bare fence.
    let close = open + block[open..].find("\n```\n").expect("the block ends") + 1;
    assert_eq!(
        &block[open..close],
        example,
        "docs/wire.md and ipc/examples/minimal_pilot.rs differ"
    );
}

#[test]
fn wire_md_states_the_signs_and_the_command_tick_definition() {
    let doc = include_str!("../../docs/wire.md");
    for needle in [
        "### Sign conventions",
        "yaws the nose **left**",
        "### What `command_tick` means",
        "**held for tick `k + 1`**",
        "### The end of a run: FINISHED",
        "pip install ./python",
        "BufferSizeExceedsMaxSupportedBufferSizeOfService",
        "DoesNotSupportRequestedMinBufferSize",
        "pilot_as_seen_by_plant",
    ] {
        assert!(doc.contains(needle), "docs/wire.md lacks {needle:?}");
    }
}
