//! Every file a command writes goes through here (issue 10, "nothing
//! lost"):
//!
//! * [`Outputs::plan`] checks every destination before anything is read or
//!   computed: its folder exists and is a folder, it is not a folder itself,
//!   it is neither an input (same path, or the same file by device and
//!   inode) nor another output. A regular destination gets its temporary
//!   file (hidden, in the same folder) right away, so an unwritable folder
//!   fails at once.
//! * Regular files are written to that temporary file and renamed into
//!   place by [`Outputs::commit`], all of them only when every one is
//!   complete: a failure commits none. An existing file keeps its
//!   permissions; a symbolic link keeps pointing where it did (the file it
//!   names is replaced).
//! * A character device or a FIFO (`--out /dev/null`, a named pipe) is
//!   written into, never replaced: its bytes are staged in the system's
//!   temporary folder and copied into it at commit.
//! * Every live temporary file is in a registry; SIGINT or SIGTERM removes
//!   them and exits with 130 or 143 ([`install_signal_cleanup`]).
//! * [`outln!`]: stdout that the reader closed (`| head -1`) ends the
//!   printing quietly instead of panicking; the command still finishes its
//!   work and its exit status.

use anyhow::{anyhow, bail, Context, Result};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Mutex;

/// Temporary files that exist now; removed on SIGINT/SIGTERM.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
static COUNTER: AtomicU64 = AtomicU64::new(0);
static STDOUT_CLOSED: AtomicBool = AtomicBool::new(false);

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

fn forget(p: &Path) {
    live().retain(|q| q != p);
}

/// Remove every registered temporary file (the signal thread's job).
fn remove_live() {
    for p in live().drain(..) {
        let _ = std::fs::remove_file(p);
    }
}

/// Start the thread that removes live temporary files on SIGINT (exit 130)
/// or SIGTERM (exit 143). `signal-hook`'s iterator moves the work out of
/// the signal handler into an ordinary thread, where deleting files and
/// taking a lock are safe.
pub fn install_signal_cleanup() {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
            std::thread::spawn(move || {
                if let Some(sig) = signals.forever().next() {
                    remove_live();
                    std::process::exit(128 + sig);
                }
            });
        }
    }
}

/// A scratch file of the command's own (not an output): registered so that
/// SIGINT/SIGTERM removes it, and removed when dropped.
pub struct Scratch(PathBuf);

impl Scratch {
    pub fn new(path: PathBuf) -> Scratch {
        live().push(path.clone());
        Scratch(path)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
        forget(&self.0);
    }
}

/// Print to stdout; a closed stdout (EPIPE) silences every later print.
pub fn print_out(args: std::fmt::Arguments) {
    if STDOUT_CLOSED.load(Ordering::Relaxed) {
        return;
    }
    let mut out = std::io::stdout().lock();
    if let Err(e) = out.write_fmt(args).and_then(|_| out.flush()) {
        STDOUT_CLOSED.store(true, Ordering::Relaxed);
        if e.kind() != std::io::ErrorKind::BrokenPipe {
            eprintln!("warning: cannot write to standard output: {e}");
        }
    }
}

/// `println!` that survives a closed stdout.
#[macro_export]
macro_rules! outln {
    () => { $crate::output::print_out(format_args!("\n")) };
    ($($t:tt)*) => { $crate::output::print_out(format_args!("{}\n", format_args!($($t)*))) };
}

/// `print!` that survives a closed stdout.
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => { $crate::output::print_out(format_args!($($t)*)) };
}

/// What a destination is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// A regular file (or none yet): temporary file + rename.
    Regular,
    /// A character device or FIFO: written into.
    Device,
}

struct Dest {
    /// As the user named it (for messages and lookup).
    path: PathBuf,
    /// Where it lands: the file a symbolic link names, else `path`.
    target: PathBuf,
    kind: Kind,
    /// The staging file (registered in [`LIVE`]).
    tmp: PathBuf,
    written: bool,
}

/// A set of outputs written together: all or none.
#[derive(Default)]
pub struct Outputs {
    dests: Vec<Dest>,
}

fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// A file name that is neither too long nor odd: `.NAME.texspace-PID-N.tmp`.
fn temp_name(target: &Path) -> String {
    let name: String = target.file_name().map(|n| n.to_string_lossy().chars().filter(|c| !c.is_control()).take(80).collect()).unwrap_or_default();
    format!(".{name}.texspace-{}-{}.tmp", std::process::id(), COUNTER.fetch_add(1, Ordering::Relaxed))
}

/// Create `path` (new, 0o666 less the umask), registered before it exists
/// so that an interrupt between the two still removes it.
fn create_registered(path: &Path) -> std::io::Result<std::fs::File> {
    live().push(path.to_path_buf());
    let mut o = std::fs::OpenOptions::new();
    o.write(true).create_new(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        o.mode(0o666);
    }
    o.open(path).inspect_err(|_| forget(path))
}

#[cfg(unix)]
fn identity(m: &std::fs::Metadata) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    Some((m.dev(), m.ino()))
}
#[cfg(not(unix))]
fn identity(_: &std::fs::Metadata) -> Option<(u64, u64)> {
    None
}

fn classify(flag: &str, path: &Path) -> Result<(Kind, PathBuf, Option<std::fs::Metadata>)> {
    let shown = path.display();
    match std::fs::metadata(path) {
        Ok(m) => {
            let ft = m.file_type();
            if ft.is_dir() {
                bail!("{flag} {shown}: is a folder; name a file");
            }
            if ft.is_file() {
                let target = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
                return Ok((Kind::Regular, target, Some(m)));
            }
            #[cfg(unix)]
            {
                use std::os::unix::fs::FileTypeExt;
                if ft.is_char_device() || ft.is_fifo() {
                    return Ok((Kind::Device, path.to_path_buf(), Some(m)));
                }
            }
            bail!("{flag} {shown}: not a regular file, character device or FIFO; refusing to write there")
        }
        Err(_) if std::fs::symlink_metadata(path).is_ok() => {
            bail!("{flag} {shown}: a symbolic link to nothing; remove it or name another file")
        }
        Err(_) => {
            let dir = folder_of(path);
            match std::fs::metadata(&dir) {
                Ok(m) if m.is_dir() => Ok((Kind::Regular, path.to_path_buf(), None)),
                Ok(_) => bail!("{flag} {shown}: {} is not a folder", dir.display()),
                Err(_) => bail!("{flag} {shown}: the folder {} does not exist", dir.display()),
            }
        }
    }
}

impl Outputs {
    /// Check every output (`(flag, path)`) against the others and against
    /// the inputs, and reserve its temporary file. Call before reading
    /// anything.
    pub fn plan(outputs: &[(&str, &Path)], inputs: &[&Path]) -> Result<Outputs> {
        let mut set = Outputs::default();
        let ins: Vec<(&Path, Option<(u64, u64)>, Option<PathBuf>)> = inputs
            .iter()
            .map(|p| (*p, std::fs::metadata(p).ok().as_ref().and_then(identity), std::fs::canonicalize(p).ok()))
            .collect();
        let mut seen: Vec<(&str, &Path, PathBuf, Option<(u64, u64)>, Kind)> = Vec::new();
        for &(flag, path) in outputs {
            let (kind, target, meta) = classify(flag, path)?;
            let id = meta.as_ref().and_then(identity);
            let is_char = meta.as_ref().is_some_and(is_char_device);
            // The same file by path (its folder canonical) or by device and inode.
            let key = std::fs::canonicalize(folder_of(&target)).unwrap_or_else(|_| folder_of(&target)).join(target.file_name().unwrap_or_default());
            if !is_char {
                for (ipath, iid, icanon) in &ins {
                    if (id.is_some() && id == *iid) || icanon.as_deref() == Some(key.as_path()) {
                        bail!("{flag} {}: is also an input ({}); writing it would destroy the input, name another file", path.display(), ipath.display());
                    }
                }
                for (oflag, opath, okey, oid, _) in &seen {
                    if *okey == key || (id.is_some() && id == *oid) {
                        bail!("{flag} {} and {oflag} {}: the same file; give each output its own", path.display(), opath.display());
                    }
                }
            }
            seen.push((flag, path, key, id, kind));
            set.reserve(path, target, kind)?;
        }
        Ok(set)
    }

    fn reserve(&mut self, path: &Path, target: PathBuf, kind: Kind) -> Result<()> {
        let dir = match kind {
            Kind::Regular => folder_of(&target),
            Kind::Device => std::env::temp_dir(),
        };
        let tmp = dir.join(temp_name(&target));
        create_registered(&tmp).with_context(|| format!("{}: cannot create a temporary file in {}", path.display(), dir.display()))?;
        self.dests.push(Dest { path: path.to_path_buf(), target, kind, tmp, written: false });
        Ok(())
    }

    fn dest(&mut self, path: &Path) -> Result<&mut Dest> {
        // The first planned and unwritten (a character device such as
        // /dev/null may be named by several outputs).
        if !self.dests.iter().any(|d| d.path == path && !d.written) {
            // Not planned: check it alone now.
            let (kind, target, _) = classify("output", path)?;
            self.reserve(path, target, kind)?;
        }
        let d = self.dests.iter_mut().find(|d| d.path == path && !d.written).ok_or_else(|| anyhow!("{}: not planned", path.display()))?;
        d.written = true;
        Ok(d)
    }

    /// Stage the output `path` through a writer on its temporary file.
    /// (A concrete buffered writer, not `dyn Write`: `.npy` output writes
    /// element by element.)
    pub fn write_with(&mut self, path: &Path, f: impl FnOnce(&mut BufWriter<std::fs::File>) -> Result<()>) -> Result<()> {
        let d = self.dest(path)?;
        let file = std::fs::OpenOptions::new().write(true).truncate(true).open(&d.tmp).with_context(|| format!("{}: cannot write", d.path.display()))?;
        let mut w = BufWriter::new(file);
        let shown = d.path.display().to_string();
        f(&mut w).with_context(|| format!("{shown}: cannot write"))?;
        w.flush().with_context(|| format!("{shown}: cannot write"))?;
        Ok(())
    }

    /// Stage the output `path` by handing a library writer that takes a
    /// path the temporary file's path instead.
    pub fn write_path(&mut self, path: &Path, f: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
        let d = self.dest(path)?;
        f(&d.tmp)
    }

    /// Stage bytes.
    pub fn bytes(&mut self, path: &Path, data: &[u8]) -> Result<()> {
        self.write_with(path, |w| Ok(w.write_all(data)?))
    }

    /// Stage an n-dimensional `.npy` array of `T` with the given shape.
    pub fn npy<T: NpyElem>(&mut self, path: &Path, shape: &[u64], data: &[T]) -> Result<()> {
        self.npy_stream::<T>(path, shape, |w| w.extend(data))
    }

    /// Stage an n-dimensional `.npy` array of `T` written piece by piece:
    /// the header (npyz's), then whatever `fill` passes to
    /// [`NpyStream::extend`], in order, as little-endian bytes. The values
    /// written must number the shape's product (checked).
    pub fn npy_stream<T: NpyElem>(&mut self, path: &Path, shape: &[u64], fill: impl FnOnce(&mut NpyStream<'_, T>) -> Result<()>) -> Result<()> {
        use npyz::WriterBuilder;
        let want: u64 = shape.iter().product();
        self.write_with(path, |w| {
            let w = npyz::WriteOptions::<T>::new().default_dtype().shape(shape).writer(w).write_header_only()?;
            let mut s = NpyStream { w, bytes: Vec::with_capacity(1 << 16), count: 0, _t: std::marker::PhantomData };
            fill(&mut s)?;
            s.flush()?;
            if s.count != want {
                bail!("internal: {} values written for shape {shape:?}", s.count);
            }
            Ok(())
        })
    }

    /// Move every staged file into place (regular files by rename, then
    /// devices and FIFOs by copying into them). Outputs planned but never
    /// written are dropped.
    pub fn commit(mut self) -> Result<()> {
        let dests = std::mem::take(&mut self.dests);
        let (mut regular, mut devices) = (Vec::new(), Vec::new());
        for d in dests {
            if !d.written {
                let _ = std::fs::remove_file(&d.tmp);
                forget(&d.tmp);
            } else if d.kind == Kind::Regular {
                regular.push(d);
            } else {
                devices.push(d);
            }
        }
        // Put back what is left so that Drop cleans up after an error.
        let result = (|| {
            for d in &regular {
                if let Ok(f) = std::fs::File::open(&d.tmp) {
                    f.sync_all().ok();
                }
                if let Ok(m) = std::fs::metadata(&d.target) {
                    std::fs::set_permissions(&d.tmp, m.permissions()).ok();
                }
            }
            for d in &regular {
                std::fs::rename(&d.tmp, &d.target).with_context(|| format!("{}: cannot move the finished file into place", d.path.display()))?;
                forget(&d.tmp);
            }
            for d in &devices {
                let mut src = std::fs::File::open(&d.tmp).with_context(|| format!("{}: cannot read back the staged output", d.path.display()))?;
                let mut dst = std::fs::OpenOptions::new().write(true).open(&d.target).with_context(|| format!("{}: cannot open for writing", d.path.display()))?;
                std::io::copy(&mut src, &mut dst).with_context(|| format!("{}: cannot write", d.path.display()))?;
                drop(src);
                let _ = std::fs::remove_file(&d.tmp);
                forget(&d.tmp);
            }
            Ok(())
        })();
        self.dests = regular.into_iter().chain(devices).collect();
        result
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        for d in &self.dests {
            let _ = std::fs::remove_file(&d.tmp);
            forget(&d.tmp);
        }
    }
}

#[cfg(unix)]
fn is_char_device(m: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::FileTypeExt;
    m.file_type().is_char_device()
}
#[cfg(not(unix))]
fn is_char_device(_: &std::fs::Metadata) -> bool {
    false
}

/// Make text from a file safe to print: control characters escaped,
/// at most `max` characters kept.
pub fn sanitize(s: &str, max: usize) -> String {
    let mut o = String::new();
    for (n, c) in s.chars().enumerate() {
        if n >= max {
            o.push_str("… (cut)");
            break;
        }
        if c.is_control() && c != '\n' {
            o.extend(c.escape_default());
        } else if c == '\u{fffd}' {
            o.push('?');
        } else {
            o.push(c);
        }
    }
    o
}

/// An element type of the `.npy` files written here, with its
/// little-endian bytes.
pub trait NpyElem: npyz::AutoSerialize + Copy {
    /// Appends the value's little-endian bytes.
    fn put(self, out: &mut Vec<u8>);
}

macro_rules! npy_elem {
    ($($t:ty),*) => {$(
        impl NpyElem for $t {
            #[inline]
            fn put(self, out: &mut Vec<u8>) {
                out.extend_from_slice(&self.to_le_bytes());
            }
        }
    )*};
}
npy_elem!(f32, f64, u8, i8, u16, i16, u32, i32, u64, i64);

/// The data part of a `.npy` being written (see [`Outputs::npy_stream`]):
/// values converted to bytes through a 64 KiB buffer.
pub struct NpyStream<'a, T> {
    w: &'a mut BufWriter<std::fs::File>,
    bytes: Vec<u8>,
    count: u64,
    _t: std::marker::PhantomData<T>,
}

impl<T: NpyElem> NpyStream<'_, T> {
    /// Appends `values`.
    pub fn extend(&mut self, values: &[T]) -> Result<()> {
        let per = std::mem::size_of::<T>().max(1);
        for piece in values.chunks((1 << 16) / per) {
            for &v in piece {
                v.put(&mut self.bytes);
            }
            self.flush()?;
        }
        self.count += values.len() as u64;
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        self.w.write_all(&self.bytes)?;
        self.bytes.clear();
        Ok(())
    }
}
