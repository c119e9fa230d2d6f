//! Parsing of the embedded measured-data files under `data/spectra/`.
//! Two layouts: column tables (`λ v1 v2 ...` per line) and groups (a
//! `[name]` line, then `λ value` lines). `#` starts a comment. These files
//! ship inside the binary and are checked by tests, so a malformed line is
//! a build defect and panics with the file and line; user files go through
//! [`super::read_spd_file`] instead, which never panics.

/// The numbers of each non-comment line, checked to have `ncols` columns;
/// returned column-major.
pub(crate) fn parse_columns(text: &str, ncols: usize, file: &str) -> Vec<Vec<f32>> {
    let mut cols = vec![Vec::new(); ncols];
    for (n, line) in text.lines().enumerate() {
        let line = strip_comment(line);
        if line.is_empty() {
            continue;
        }
        let nums = parse_numbers(line, file, n + 1);
        assert_eq!(
            nums.len(),
            ncols,
            "{file}:{}: expected {ncols} columns",
            n + 1
        );
        for (c, v) in cols.iter_mut().zip(nums) {
            c.push(v);
        }
    }
    cols
}

/// `(name, interleaved λ/value samples)` for each `[name]` group, in file order.
pub(crate) fn parse_groups(text: &str, file: &str) -> Vec<(String, Vec<f32>)> {
    let mut groups: Vec<(String, Vec<f32>)> = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = strip_comment(line);
        if line.is_empty() {
            continue;
        }
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            groups.push((name.to_string(), Vec::new()));
            continue;
        }
        let nums = parse_numbers(line, file, n + 1);
        assert_eq!(nums.len(), 2, "{file}:{}: expected `lambda value`", n + 1);
        match groups.last_mut() {
            Some(g) => g.1.extend(nums),
            None => panic!("{file}:{}: samples before the first [name]", n + 1),
        }
    }
    groups
}

fn strip_comment(line: &str) -> &str {
    match line.find('#') {
        Some(i) => line[..i].trim(),
        None => line.trim(),
    }
}

fn parse_numbers(line: &str, file: &str, n: usize) -> Vec<f32> {
    line.split_whitespace()
        .map(|t| {
            t.parse::<f32>()
                .unwrap_or_else(|_| panic!("{file}:{n}: bad number {t:?}"))
        })
        .collect()
}
