//! The register table in the crate docs and in docs/protocol.md is the one the code serves:
//! both are rendered from `REGISTERS` and must match it byte for byte.
//! Run with `FORMWORK_BLESS=1` to rewrite the crate-doc copy after changing the map.

use formwork_shared::registers::write_markdown_table;

fn rendered() -> String {
    let mut table = String::new();
    write_markdown_table(&mut table).expect("formatting into a String cannot fail");
    table
}

#[test]
fn crate_docs_carry_the_served_table() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/src/register_table.md");
    let expected = format!("# Register table\n\n{}", rendered());
    if std::env::var_os("FORMWORK_BLESS").is_some() {
        std::fs::write(path, &expected).expect("write register_table.md");
    }
    let actual = std::fs::read_to_string(path).expect("read register_table.md");
    assert_eq!(
        actual, expected,
        "src/register_table.md is stale: rerun with FORMWORK_BLESS=1"
    );
}

#[test]
fn protocol_doc_carries_the_served_table() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/protocol.md");
    let doc = std::fs::read_to_string(path).expect("read docs/protocol.md");
    let table = rendered();
    assert!(
        doc.contains(&table),
        "docs/protocol.md's register table differs from the map; paste this:\n{table}"
    );
}
