//! Fully duplicated rows of a table (every cell the same as in an earlier row, as when a log
//! is appended to itself): found from one 64-bit hash per row, sorted, and every pair of equal
//! hashes compared cell by cell, so a hash collision is never taken for a duplicate.

use rayon::prelude::*;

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

/// A fast 64-bit hash of `bytes` (word at a time, then mixed). Not meant to resist chosen
/// input: rows of equal hashes are compared in full, a collision costs one comparison.
pub fn hash_bytes(bytes: &[u8]) -> u64 {
    const K: u64 = 0x517c_c1b7_2722_0a95;
    let step = |h: u64, w: u64| (h.rotate_left(5) ^ w).wrapping_mul(K);
    let mut h = bytes.len() as u64;
    let mut words = bytes.chunks_exact(8);
    for w in &mut words {
        h = step(h, u64::from_le_bytes(w.try_into().unwrap_or([0; 8])));
    }
    let rest = words.remainder();
    if !rest.is_empty() {
        let mut w = [0u8; 8];
        w[..rest.len()].copy_from_slice(rest);
        h = step(h, u64::from_le_bytes(w));
    }
    h ^= h >> 33;
    h = h.wrapping_mul(0xff51_afd7_ed55_8ccd);
    h ^ (h >> 33)
}

/// A row's cells (trimmed of blanks by the caller) appended to `out`, each after its length:
/// equal rows give equal bytes, and cells are never run together.
pub fn push_cells<'a>(out: &mut Vec<u8>, cells: impl Iterator<Item = &'a [u8]>) {
    for c in cells {
        out.extend_from_slice(&c.len().to_le_bytes());
        out.extend_from_slice(c);
    }
}

/// The hash of a line of a plain CSV body (no quotes, no line end) that two lines with the
/// same trimmed cells share: the hash of its bytes without ASCII blanks; `blank` says whether
/// it has any.
pub fn line_hash(line: &[u8], blank: bool) -> u64 {
    if blank {
        let kept: Vec<u8> = line
            .iter()
            .copied()
            .filter(|b| !b.is_ascii_whitespace())
            .collect();
        hash_bytes(&kept)
    } else {
        hash_bytes(line)
    }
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
            .map(|r| {
                let mut bytes = Vec::new();
                push_cells(&mut bytes, cells(r).iter().map(|c| c.as_bytes()));
                hash_bytes(&bytes)
            })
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
    fn lines_with_the_same_trimmed_cells_hash_alike() {
        let body = b"1,2\n3,4\n1, 2\n5,6";
        let h = |a: usize, b: usize| line_hash(&body[a..b], body[a..b].contains(&b' '));
        assert_eq!(h(0, 3), h(8, 12));
        assert_ne!(h(0, 3), h(4, 7));
        let cells: Vec<&[u8]> = plain_cells(body, 8).collect();
        assert_eq!(cells, [&b"1"[..], b"2"]);
        assert_eq!(plain_cells(body, 13).collect::<Vec<_>>(), [&b"5"[..], b"6"]);
    }
}
