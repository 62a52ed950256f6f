//! Every section citation of the project's theory and design documents resolves.
//!
//! Scanned: `src/`, `stdlib/`, `scripts/` and `tests/` (files ending in `.rs`, `.rhai`, `.md`),
//! `README.md` and `docs/*.md`. The test fails, listing `file:line`, when a citation names a
//! section that `docs/THEORY.md` or `docs/DESIGN.md` does not define.
//!
//! **Sections.** A section id is defined by a Markdown heading whose text begins with the section
//! sign and the id, e.g. `## §E — …`, `### §E.1 Newmark …`, `### §C-1 Validation: …`.
//!
//! **Citations.** A section sign followed by an id, where the id is made of upper-case letters,
//! digits, `.` and `-` (so `A.6`, `C-1`, `6`), with trailing `.` and `-` dropped: "§E.1." cites
//! E.1, "§F.1's" cites F.1, "§C." cites C. The document is
//! * the name right before the sign, `THEORY.md`, `THEORY`, `DESIGN.md` or `DESIGN` (spaces
//!   between are allowed): "THEORY.md §E.1", "THEORY §A.8";
//!   Any other Markdown file name there (e.g. `VALIDATION.md`) makes it a citation of that
//!   file, which is not checked;
//! * otherwise the document named by the previous citation on the same line:
//!   "THEORY.md §E.2, §F.2" cites E.2 and F.2 of THEORY.md;
//! * otherwise the file's own document: bare citations in `docs/THEORY.md` and
//!   `docs/VALIDATION.md` (whose tables cite THEORY's sections) refer to THEORY.md, in
//!   `docs/DESIGN.md` to DESIGN.md;
//! * otherwise it is not a citation of these documents (e.g. a clause of a standard).
//!
//! A range written with an en dash, "§A.1–A.5", cites both ends.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The document a citation names: one of the two checked here, or another Markdown file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Doc {
    Theory,
    Design,
    /// Another document, e.g. `VALIDATION.md §4.1`: not checked.
    Other,
}

impl Doc {
    fn file(self) -> &'static str {
        match self {
            Doc::Theory => "THEORY.md",
            Doc::Design => "DESIGN.md",
            Doc::Other => "another document",
        }
    }
}

/// One citation: the document, the section id and the 1-based line.
#[derive(Clone, Debug, PartialEq, Eq)]
struct Citation {
    doc: Doc,
    id: String,
    line: usize,
}

const SECTION: char = '\u{a7}';

/// The section id at the start of `s` (the text right after the section sign), with trailing
/// `.` and `-` removed; empty when `s` does not start with an id character.
fn parse_id(s: &str) -> String {
    let id: String = s
        .chars()
        .take_while(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || *c == '.' || *c == '-')
        .collect();
    id.trim_end_matches(['.', '-']).to_string()
}

/// The document named right before a section sign (`before` is the line up to the sign).
fn named_doc(before: &str) -> Option<Doc> {
    let b = before.trim_end();
    if b.ends_with("THEORY.md") || b.ends_with("THEORY") {
        Some(Doc::Theory)
    } else if b.ends_with("DESIGN.md") || b.ends_with("DESIGN") {
        Some(Doc::Design)
    } else if b.ends_with(".md") {
        Some(Doc::Other)
    } else {
        None
    }
}

/// The document bare citations refer to in the file at `rel` (a path relative to the repository
/// root, with `/` separators).
fn default_doc(rel: &str) -> Option<Doc> {
    match rel {
        "docs/THEORY.md" | "docs/VALIDATION.md" => Some(Doc::Theory),
        "docs/DESIGN.md" => Some(Doc::Design),
        _ => None,
    }
}

/// Every citation in `text` (rules in the module doc), including those of other documents.
fn citations(text: &str, default: Option<Doc>) -> Vec<Citation> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let mut previous: Option<Doc> = None;
        for (pos, _) in line.match_indices(SECTION) {
            let after = &line[pos + SECTION.len_utf8()..];
            let id = parse_id(after);
            if id.is_empty() {
                continue;
            }
            let Some(doc) = named_doc(&line[..pos]).or(previous).or(default) else {
                continue;
            };
            previous = Some(doc);
            let rest = &after[id.len()..];
            out.push(Citation {
                doc,
                id,
                line: i + 1,
            });
            // "§A.1–A.5": the far end of a range without its own section sign.
            if let Some(far) = rest.trim_start_matches(['.', '-']).strip_prefix('–') {
                let far = parse_id(far);
                if !far.is_empty() {
                    out.push(Citation {
                        doc,
                        id: far,
                        line: i + 1,
                    });
                }
            }
        }
    }
    out
}

/// The section ids a Markdown document defines: headings whose text starts with the sign.
fn section_ids(markdown: &str) -> BTreeSet<String> {
    markdown
        .lines()
        .filter_map(|line| {
            let t = line.trim_start();
            let text = t.trim_start_matches('#');
            if text.len() == t.len() || !text.starts_with(char::is_whitespace) {
                return None;
            }
            let id = parse_id(text.trim_start().strip_prefix(SECTION)?);
            (!id.is_empty()).then_some(id)
        })
        .collect()
}

/// `file:line: …` for every citation in `files` (relative path, text) that names no section.
fn unresolved(
    files: &[(String, String)],
    theory: &BTreeSet<String>,
    design: &BTreeSet<String>,
) -> Vec<String> {
    let mut out = Vec::new();
    for (rel, text) in files {
        for c in citations(text, default_doc(rel)) {
            let known = match c.doc {
                Doc::Theory => theory,
                Doc::Design => design,
                Doc::Other => continue,
            };
            if !known.contains(&c.id) {
                out.push(format!(
                    "{rel}:{}: {} {SECTION}{} has no such section in docs/{}",
                    c.line,
                    c.doc.file(),
                    c.id,
                    c.doc.file()
                ));
            }
        }
    }
    out
}

/// Files under `dir` (recursively) ending in one of `exts`, in a stable order.
fn collect(dir: &Path, exts: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for p in paths {
        if p.is_dir() {
            collect(&p, exts, out);
        } else if p
            .extension()
            .and_then(|e| e.to_str())
            .is_some_and(|e| exts.contains(&e))
        {
            out.push(p);
        }
    }
}

/// The scanned files of the repository as (relative path, text).
fn repository_files(root: &Path) -> Vec<(String, String)> {
    let mut paths = Vec::new();
    for dir in ["src", "stdlib", "scripts", "tests"] {
        collect(&root.join(dir), &["rs", "rhai", "md"], &mut paths);
    }
    collect(&root.join("docs"), &["md"], &mut paths);
    paths.push(root.join("README.md"));
    paths
        .into_iter()
        .filter_map(|p| {
            let text = std::fs::read_to_string(&p).ok()?;
            let rel = p
                .strip_prefix(root)
                .ok()?
                .to_string_lossy()
                .replace('\\', "/");
            Some((rel, text))
        })
        .collect()
}

#[test]
fn every_theory_and_design_citation_resolves() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let read = |doc: &str| {
        std::fs::read_to_string(root.join("docs").join(doc))
            .unwrap_or_else(|e| panic!("docs/{doc} must exist: {e}"))
    };
    let theory = section_ids(&read("THEORY.md"));
    let design = section_ids(&read("DESIGN.md"));
    let files = repository_files(root);
    let count: usize = files
        .iter()
        .map(|(rel, text)| {
            citations(text, default_doc(rel))
                .iter()
                .filter(|c| c.doc != Doc::Other)
                .count()
        })
        .sum();
    // The repository cites these documents dozens of times; finding none means the scan broke.
    assert!(
        count > 50,
        "only {count} citations found: the scan is broken"
    );
    let bad = unresolved(&files, &theory, &design);
    assert!(
        bad.is_empty(),
        "{} citation(s) name no section (a section is a heading starting with {SECTION}ID):\n{}",
        bad.len(),
        bad.join("\n")
    );
}

#[test]
fn a_missing_section_is_reported_with_file_and_line() {
    // Built at run time so that this file itself holds no citation of a missing section.
    let s = SECTION;
    let theory = section_ids(&format!(
        "# T\n\n## {s}E — dynamics\n### {s}E.1 Newmark\n#### {s}C-1 Validation\nnot a heading {s}Z\n"
    ));
    let design = section_ids(&format!("## {s}6 — Targets\n"));
    assert_eq!(
        theory.iter().map(String::as_str).collect::<Vec<_>>(),
        ["C-1", "E", "E.1"]
    );
    let text = format!(
        "// fine: THEORY.md {s}E.1. and THEORY {s}C-1, DESIGN.md {s}6's target\n\
         // missing: THEORY.md {s}Q.7's formula\n\
         // a standard's clause {s}3.2.6 is not ours\n"
    );
    let files = vec![("src/made_up.rs".to_string(), text)];
    let bad = unresolved(&files, &theory, &design);
    assert_eq!(
        bad,
        [format!(
            "src/made_up.rs:2: THEORY.md {s}Q.7 has no such section in docs/THEORY.md"
        )]
    );
}

#[test]
fn punctuation_ranges_lists_and_file_defaults() {
    let s = SECTION;
    let ids = |text: &str, default| -> Vec<(Doc, String)> {
        citations(text, default)
            .into_iter()
            .map(|c| (c.doc, c.id))
            .collect()
    };
    let t = |id: &str| (Doc::Theory, id.to_string());
    let d = |id: &str| (Doc::Design, id.to_string());
    assert_eq!(
        ids(
            &format!("(THEORY.md {s}E.1.) {s}F.1's {s}C. DESIGN.md {s}6."),
            None
        ),
        [t("E.1"), t("F.1"), t("C"), d("6")]
    );
    assert_eq!(
        ids(
            &format!("THEORY {s}A.1–A.5 and (THEORY.md {s}A.2–{s}A.4)"),
            None
        ),
        [t("A.1"), t("A.5"), t("A.2"), t("A.4")]
    );
    // Bare citations: the line's previous document, then the file's own, else none.
    assert!(ids(&format!("see {s}B"), None).is_empty());
    assert_eq!(ids(&format!("see {s}B"), Some(Doc::Design)), [d("B")]);
    assert_eq!(
        ids(&format!("DESIGN.md {s}2, {s}3"), Some(Doc::Theory)),
        [d("2"), d("3")]
    );
    // Another document's sections are its own, and so are the bare ones after them.
    assert_eq!(
        ids(
            &format!("VALIDATION.md {s}4.1, {s}5; THEORY.md {s}E"),
            Some(Doc::Theory)
        ),
        [
            (Doc::Other, "4.1".to_string()),
            (Doc::Other, "5".to_string()),
            t("E")
        ]
    );
    assert!(ids(&format!("{s} alone, {s}lower"), Some(Doc::Theory)).is_empty());
    assert_eq!(default_doc("docs/VALIDATION.md"), Some(Doc::Theory));
    assert_eq!(default_doc("src/lib.rs"), None);
}
