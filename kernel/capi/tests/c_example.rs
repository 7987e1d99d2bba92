//! The C example of `docs/embedding.md`: the code block on the page is
//! `examples/embed.c` verbatim, it compiles with warnings as errors, and it prints what
//! the page says it prints.

mod common;

use std::path::Path;

/// The first ```c block of the page.
fn code_block(page: &str) -> &str {
    let start = page.find("\n```c\n").expect("a ```c block") + "\n```c\n".len();
    let len = page[start..].find("\n```\n").expect("the end of the block") + 1;
    &page[start..start + len]
}

#[test]
fn the_page_shows_the_example_file() {
    let dir = common::crate_dir();
    let page = std::fs::read_to_string(dir.join("../../docs/embedding.md")).unwrap();
    let file = std::fs::read_to_string(dir.join("examples/embed.c")).unwrap();
    assert_eq!(
        code_block(&page),
        file,
        "docs/embedding.md and examples/embed.c differ"
    );
}

#[test]
fn the_example_compiles_and_prints_what_the_page_says() {
    let exe = common::build("embed", &["examples/embed.c"], common::Link::Static);
    let out = common::run(Path::new(&exe), &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let printed = String::from_utf8(out.stdout).unwrap();
    let page =
        std::fs::read_to_string(common::crate_dir().join("../../docs/embedding.md")).unwrap();
    let claim = format!("It prints `{}`", printed.trim_end());
    assert!(page.contains(&claim), "the page does not say: {claim}");
}
