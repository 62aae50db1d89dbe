//! The OBJ and PLY readers' input: any reader, read a block at a time into
//! one buffer (not the whole file), handed out as lines or as byte runs.
//! The buffer grows only when one line or one token is longer than it, so
//! memory stays at the block size plus the longest line, whatever the
//! file's length.

use std::io::{self, Read};
use std::ops::Range;

/// Bytes read from the source at a time.
const BLOCK: usize = 1 << 18;

pub(crate) struct Source<R> {
    src: R,
    buf: Vec<u8>,
    /// `buf[start..end]` is read and not yet consumed.
    start: usize,
    end: usize,
    eof: bool,
    /// Offset in the input of `buf[0]`.
    base: u64,
}

impl<R: Read> Source<R> {
    /// `len`: the input's length when known (a shorter input gets a
    /// smaller buffer).
    pub(crate) fn new(src: R, len: Option<u64>) -> Self {
        let size = len.map_or(BLOCK, |n| (n.saturating_add(1) as usize).clamp(64, BLOCK));
        Source {
            src,
            buf: vec![0; size],
            start: 0,
            end: 0,
            eof: false,
            base: 0,
        }
    }

    /// How many bytes of the input have been consumed.
    pub(crate) fn offset(&self) -> u64 {
        self.base + self.start as u64
    }

    /// Reads once more from the source, making room first (moving what is
    /// left to the front, or growing the buffer when it is all unconsumed).
    fn more(&mut self) -> io::Result<()> {
        if self.start > 0 {
            self.buf.copy_within(self.start..self.end, 0);
            self.base += self.start as u64;
            self.end -= self.start;
            self.start = 0;
        }
        if self.end == self.buf.len() {
            let grown = self.buf.len() * 2;
            self.buf.resize(grown, 0);
        }
        loop {
            match self.src.read(&mut self.buf[self.end..]) {
                Ok(0) => {
                    self.eof = true;
                    return Ok(());
                }
                Ok(k) => {
                    self.end += k;
                    return Ok(());
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
    }

    /// At least `n` unconsumed bytes (fewer only at the end of the input).
    #[inline]
    pub(crate) fn fill(&mut self, n: usize) -> io::Result<&[u8]> {
        while self.end - self.start < n && !self.eof {
            self.more()?;
        }
        Ok(&self.buf[self.start..self.end])
    }

    #[inline]
    pub(crate) fn consume(&mut self, n: usize) {
        debug_assert!(self.start + n <= self.end);
        self.start += n;
    }

    /// The next line without its `\n` (where it lies: [`Source::get`]), and
    /// whether one ended it; `None` at the end of the input. As
    /// `split(|&b| b == b'\n')` over the whole input, less a last empty line.
    /// A line longer than `max` bytes is refused before more of it is read.
    pub(crate) fn line(&mut self, max: usize) -> Result<Option<(Range<usize>, bool)>, TokenError> {
        let mut searched = 0;
        loop {
            if let Some(p) = memchr::memchr(b'\n', &self.buf[self.start + searched..self.end]) {
                let line = self.start..self.start + searched + p;
                self.start = line.end + 1;
                return Ok(Some((line, true)));
            }
            searched = self.end - self.start;
            if searched > max {
                return Err(TokenError::TooLong);
            }
            if self.eof {
                if searched == 0 {
                    return Ok(None);
                }
                let line = self.start..self.end;
                self.start = self.end;
                return Ok(Some((line, false)));
            }
            self.more()?;
        }
    }

    /// The bytes of a line [`Source::line`] just gave.
    pub(crate) fn get(&self, r: Range<usize>) -> &[u8] {
        &self.buf[r]
    }

    /// Skips ASCII whitespace and returns the next run of non-whitespace
    /// bytes (consumed), at most `max` long; `Ok(None)` at the end of the
    /// input.
    pub(crate) fn token(&mut self, max: usize) -> Result<Option<&[u8]>, TokenError> {
        loop {
            let b = self.fill(1)?;
            if b.is_empty() {
                return Ok(None);
            }
            match b.iter().position(|c| !c.is_ascii_whitespace()) {
                Some(p) => {
                    self.consume(p);
                    break;
                }
                None => {
                    let n = b.len();
                    self.consume(n);
                }
            }
        }
        let mut have = 0;
        loop {
            let b = &self.buf[self.start..self.end];
            if let Some(p) = b[have..].iter().position(|c| c.is_ascii_whitespace()) {
                let tok = self.start..self.start + have + p;
                self.start = tok.end;
                return Ok(Some(&self.buf[tok]));
            }
            have = b.len();
            if have > max {
                return Err(TokenError::TooLong);
            }
            if self.eof {
                let tok = self.start..self.end;
                self.start = self.end;
                return Ok(Some(&self.buf[tok]));
            }
            self.more()?;
        }
    }
}

/// Why [`Source::token`] or [`Source::line`] gave nothing.
pub(crate) enum TokenError {
    Io(io::Error),
    TooLong,
}

impl From<io::Error> for TokenError {
    fn from(e: io::Error) -> Self {
        TokenError::Io(e)
    }
}
