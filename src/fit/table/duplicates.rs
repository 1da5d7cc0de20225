//! Fully duplicated rows of a table (every cell the same as in an earlier row, as when a log
//! is appended to itself): found from one 64-bit hash per row, sorted, and every pair of equal
//! hashes compared cell by cell, so a hash collision is never taken for a duplicate.

use rayon::prelude::*;
use std::hash::Hasher;

/// The rows that repeat an earlier row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Repeats {
    /// The first row (0-based) that repeats an earlier one ...
    pub row: usize,
    /// ... and the earliest row it repeats.
    pub of: usize,
    /// How many rows repeat an earlier row.
    pub count: usize,
}

/// The hash of a row from its cells (trimmed of blanks by the caller).
pub fn hash_cells<'a>(cells: impl Iterator<Item = &'a [u8]>) -> u64 {
    let mut h = std::hash::DefaultHasher::new();
    for c in cells {
        h.write_usize(c.len());
        h.write(c);
    }
    h.finish()
}

/// The repeated rows among rows whose hashes are `hashes`; `same(i, j)` says whether rows i
/// and j have the same cells. `None` when no row repeats another. O(n log n).
pub fn find(hashes: &[u64], same: impl Fn(usize, usize) -> bool) -> Option<Repeats> {
    let mut order: Vec<(u64, usize)> = hashes.iter().copied().zip(0..).collect();
    order.par_sort_unstable();
    let mut found: Option<Repeats> = None;
    let mut count = 0;
    // Rows of one hash in input order; `firsts` the first of each distinct row among them
    // (one, but for a collision).
    let mut firsts: Vec<usize> = Vec::new();
    for group in order.chunk_by(|a, b| a.0 == b.0) {
        if group.len() < 2 {
            continue;
        }
        firsts.clear();
        for &(_, j) in group {
            match firsts.iter().find(|&&i| same(i, j)) {
                Some(&i) => {
                    count += 1;
                    if found.is_none_or(|f| j < f.row) {
                        found = Some(Repeats {
                            row: j,
                            of: i,
                            count: 0,
                        });
                    }
                }
                None => firsts.push(j),
            }
        }
    }
    found.map(|f| Repeats { count, ..f })
}

/// The cells of the line of a plain CSV body (no quotes) starting at `start`, trimmed.
pub fn plain_cells(body: &[u8], start: usize) -> impl Iterator<Item = &[u8]> {
    let end = body[start..]
        .iter()
        .position(|&b| b == b'\n')
        .map_or(body.len(), |p| start + p);
    body[start..end]
        .split(|&b| b == b',')
        .map(<[u8]>::trim_ascii)
}

/// The start of every line of a plain CSV body (each line one row, the last one with or
/// without its newline) and its hash, chunk by chunk in parallel; `bounds` split the body at
/// line starts.
pub fn plain_rows(body: &[u8], bounds: &[usize]) -> (Vec<usize>, Vec<u64>) {
    let parts: Vec<(Vec<usize>, Vec<u64>)> = bounds
        .par_windows(2)
        .map(|w| {
            let (mut starts, mut hashes) = (Vec::new(), Vec::new());
            let mut p = w[0];
            while p < w[1] {
                starts.push(p);
                hashes.push(hash_cells(plain_cells(body, p)));
                p = body[p..w[1]]
                    .iter()
                    .position(|&b| b == b'\n')
                    .map_or(w[1], |e| p + e + 1);
            }
            (starts, hashes)
        })
        .collect();
    let mut starts = Vec::with_capacity(parts.iter().map(|p| p.0.len()).sum());
    let mut hashes = Vec::with_capacity(starts.capacity());
    for (s, h) in parts {
        starts.extend(s);
        hashes.extend(h);
    }
    (starts, hashes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn repeats(rows: &[&str]) -> Option<Repeats> {
        let cells = |r: &str| {
            r.split(',')
                .map(|c| c.trim().to_string())
                .collect::<Vec<_>>()
        };
        let hashes: Vec<u64> = rows
            .iter()
            .map(|r| hash_cells(cells(r).iter().map(|c| c.as_bytes())))
            .collect();
        find(&hashes, |i, j| cells(rows[i]) == cells(rows[j]))
    }

    #[test]
    fn the_first_repeat_is_named_with_the_row_it_repeats_and_all_are_counted() {
        assert_eq!(repeats(&["1,2", "3,4", "5,6"]), None);
        let r = repeats(&["1,2", "3,4", "5,6", "3, 4", "1,2", "1,2"]);
        assert_eq!(
            r,
            Some(Repeats {
                row: 3,
                of: 1,
                count: 3
            })
        );
        // cells are compared whole: "1,23" is not "12,3"
        assert_eq!(repeats(&["1,23", "12,3"]), None);
    }

    #[test]
    fn a_hash_collision_is_no_duplicate() {
        let rows = ["a", "b", "a", "b"];
        // every row given the same hash: only equal cells count
        let r = find(&[7; 4], |i, j| rows[i] == rows[j]).unwrap();
        assert_eq!((r.row, r.of, r.count), (2, 0, 2));
        assert_eq!(find(&[7; 2], |i, j| rows[i] == rows[j]), None);
    }

    #[test]
    fn plain_rows_split_lines_at_any_chunk_bounds() {
        let body = b"1,2\n3,4\n1, 2\n5,6";
        let (starts, hashes) = plain_rows(body, &[0, 8, body.len()]);
        assert_eq!(starts, [0, 4, 8, 13]);
        assert_eq!(hashes[0], hashes[2]);
        let cells: Vec<&[u8]> = plain_cells(body, 8).collect();
        assert_eq!(cells, [&b"1"[..], b"2"]);
    }
}
