//! Byte spans into the model source and their line/column form.

use std::ops::Range;

/// A half-open byte range `start..end` into the source text.
///
/// Offsets are `u32` to keep AST nodes small; model files are far below 4 GiB, and
/// [`crate::parse`] refuses larger inputs with a diagnostic.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, Default)]
pub struct Span {
    /// First byte of the spanned text.
    pub start: u32,
    /// One past the last byte of the spanned text.
    pub end: u32,
}

impl Span {
    /// A span from byte offsets; offsets beyond `u32::MAX` saturate.
    pub fn new(start: usize, end: usize) -> Self {
        let clamp = |x: usize| u32::try_from(x).unwrap_or(u32::MAX);
        Span {
            start: clamp(start),
            end: clamp(end.max(start)),
        }
    }

    /// An empty span at `offset`, used to point between two tokens or at end of file.
    pub fn point(offset: usize) -> Self {
        Span::new(offset, offset)
    }

    /// The smallest span covering both `self` and `other`.
    pub fn to(self, other: Span) -> Span {
        Span {
            start: self.start.min(other.start),
            end: self.end.max(other.end),
        }
    }

    /// The span as a `usize` range, for slicing the source.
    pub fn range(self) -> Range<usize> {
        self.start as usize..self.end as usize
    }

    /// Length in bytes.
    pub fn len(self) -> usize {
        (self.end - self.start) as usize
    }

    /// True for a zero-width span.
    pub fn is_empty(self) -> bool {
        self.end == self.start
    }
}

/// Largest char boundary of `source` that is `<= offset` (clamped to the source length).
pub(crate) fn floor_boundary(source: &str, offset: usize) -> usize {
    let mut at = offset.min(source.len());
    while !source.is_char_boundary(at) {
        at -= 1;
    }
    at
}

/// The 1-based line and column of byte `offset` in `source`.
///
/// Columns count characters (a tab or a `é` is one column), matching the
/// `--> path:line:col` header of [`crate::render`]. An offset past the end or inside a
/// multi-byte character is moved back to the nearest character start.
pub fn line_col(source: &str, offset: u32) -> (usize, usize) {
    let at = floor_boundary(source, offset as usize);
    let before = &source[..at];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let col = before[line_start..].chars().count() + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_chars_not_bytes() {
        let src = "ab\nθx = 1\n\tz";
        assert_eq!(line_col(src, 0), (1, 1));
        assert_eq!(line_col(src, 2), (1, 3));
        assert_eq!(line_col(src, 3), (2, 1));
        // `θ` is two bytes: `x` is byte 5 but column 2.
        assert_eq!(line_col(src, 5), (2, 2));
        // Inside `θ` snaps back to its start.
        assert_eq!(line_col(src, 4), (2, 1));
        assert_eq!(line_col(src, 12), (3, 2));
        // Past the end clamps to the end.
        assert_eq!(line_col(src, 999), (3, 3));
        assert_eq!(line_col("", 0), (1, 1));
    }

    #[test]
    fn span_join_and_len() {
        let a = Span::new(3, 5);
        let b = Span::new(8, 12);
        assert_eq!(a.to(b), Span::new(3, 12));
        assert_eq!(b.to(a).len(), 9);
        assert!(Span::point(4).is_empty());
        assert_eq!(Span::new(5, 2), Span::new(5, 5));
    }
}
