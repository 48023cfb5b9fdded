//! Reading and writing files safely: inputs must be regular files below a
//! size limit; outputs are written whole or not at all, never onto a
//! device, FIFO or directory, never replacing a symlink (the link's target
//! is written), and never onto one of the command's own inputs.
//!
//! The input size limit is [`DEFAULT_MAX_INPUT_BYTES`] (1 GiB, far above any
//! model, motion, ground-reaction or C3D file of a lab trial), overridable
//! with the environment variable `SINEW_MAX_INPUT_BYTES` (bytes, or with a
//! `K`, `M`, `G` suffix: `4G`) or [`set_max_input_bytes`].
//!
//! An output is written to a temporary file beside it and moved onto it
//! when complete ([`move_into_place`]), so a reader (or a failed run) never
//! sees half a file. By default the data are not flushed to the storage
//! device first (`fsync`):
//! on a busy disk each flush waits for everyone's pending writes, tens of
//! milliseconds, more than a whole IK or ID run. Set the environment
//! variable `SINEW_FSYNC=1` (or call [`set_durable_writes`]) to flush every
//! output before it is moved into place, so that it also survives a power cut.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};

use crate::IoError;

/// Default largest input file, bytes (1 GiB).
pub const DEFAULT_MAX_INPUT_BYTES: u64 = 1 << 30;

/// 0 = not set yet (read from the environment on first use).
static MAX_INPUT: AtomicU64 = AtomicU64::new(0);

/// `1000`, `64K`, `512M`, `2G` (powers of 1024; case-insensitive).
pub fn parse_byte_size(s: &str) -> Option<u64> {
    let s = s.trim();
    let (num, mult) = match s.chars().last()?.to_ascii_uppercase() {
        'K' => (&s[..s.len() - 1], 1u64 << 10),
        'M' => (&s[..s.len() - 1], 1 << 20),
        'G' => (&s[..s.len() - 1], 1 << 30),
        'T' => (&s[..s.len() - 1], 1 << 40),
        _ => (s, 1),
    };
    num.trim().parse::<u64>().ok()?.checked_mul(mult).filter(|v| *v > 0)
}

/// The input size limit in force, bytes.
pub fn max_input_bytes() -> u64 {
    let v = MAX_INPUT.load(Ordering::Relaxed);
    if v != 0 {
        return v;
    }
    let v = std::env::var("SINEW_MAX_INPUT_BYTES").ok().and_then(|s| parse_byte_size(&s)).unwrap_or(DEFAULT_MAX_INPUT_BYTES);
    MAX_INPUT.store(v, Ordering::Relaxed);
    v
}

/// 0 = not read yet, 1 = off, 2 = on.
static DURABLE: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

/// Whether outputs are flushed to the storage device before they are
/// moved into place (`SINEW_FSYNC` = `1`, `true`, `yes` or `on`; see the
/// module docs).
pub fn durable_writes() -> bool {
    match DURABLE.load(Ordering::Relaxed) {
        1 => false,
        2 => true,
        _ => {
            let on = std::env::var("SINEW_FSYNC").is_ok_and(|v| ["1", "true", "yes", "on"].iter().any(|t| v.trim().eq_ignore_ascii_case(t)));
            DURABLE.store(if on { 2 } else { 1 }, Ordering::Relaxed);
            on
        }
    }
}

/// Flush outputs to the storage device before renaming them (`true`), or
/// not (`false`, the default), for this process.
pub fn set_durable_writes(on: bool) {
    DURABLE.store(if on { 2 } else { 1 }, Ordering::Relaxed);
}

/// Set the input size limit for this process, bytes.
pub fn set_max_input_bytes(limit: u64) {
    MAX_INPUT.store(limit.max(1), Ordering::Relaxed);
}

fn kind_of(ft: &std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if ft.is_dir() {
        "a directory"
    } else if ft.is_fifo() {
        "a FIFO (named pipe)"
    } else if ft.is_char_device() {
        "a character device"
    } else if ft.is_block_device() {
        "a block device"
    } else if ft.is_socket() {
        "a socket"
    } else if ft.is_symlink() {
        "a symbolic link"
    } else {
        "a regular file"
    }
}

fn refused(path: &Path, msg: String) -> IoError {
    IoError::Refused { path: path.to_path_buf(), msg }
}

/// Read a whole input file of at most `limit` bytes. Refuses, before
/// opening it, anything but a regular file (following symlinks): a device
/// such as `/dev/zero` would never end, a FIFO would block.
pub fn read_input_limited(path: &Path, limit: u64) -> Result<Vec<u8>, IoError> {
    let read_err = |source| IoError::Read { path: path.to_path_buf(), source };
    let meta = std::fs::metadata(path).map_err(read_err)?;
    if !meta.is_file() {
        return Err(refused(path, format!("not a regular file ({}): expected a data file", kind_of(&meta.file_type()))));
    }
    let too_big = |n: u64| {
        refused(path, format!("the file has {n} bytes, more than the input limit of {limit} bytes; set SINEW_MAX_INPUT_BYTES (e.g. 4G) to read larger files"))
    };
    if meta.len() > limit {
        return Err(too_big(meta.len()));
    }
    let f = std::fs::File::open(path).map_err(read_err)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    f.take(limit + 1).read_to_end(&mut bytes).map_err(read_err)?;
    if bytes.len() as u64 > limit {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// [`read_input_limited`] with the limit in force ([`max_input_bytes`]).
pub fn read_input(path: &Path) -> Result<Vec<u8>, IoError> {
    read_input_limited(path, max_input_bytes())
}

/// An input file as UTF-8 text (an error naming the file otherwise).
pub fn read_input_string(path: &Path) -> Result<String, IoError> {
    String::from_utf8(read_input(path)?).map_err(|e| IoError::Read {
        path: path.to_path_buf(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text: {}", e.utf8_error())),
    })
}

/// An input file as text, invalid UTF-8 replaced (it can only affect labels).
pub fn read_input_lossy(path: &Path) -> Result<String, IoError> {
    let bytes = read_input(path)?;
    Ok(match String::from_utf8(bytes) {
        Ok(s) => s,
        Err(e) => String::from_utf8_lossy(e.as_bytes()).into_owned(),
    })
}

/// Where writing `path` really lands: the final target of a chain of
/// symlinks (which need not exist yet), so that the link itself is kept.
pub fn resolve_output(path: &Path) -> Result<PathBuf, IoError> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let t = std::fs::read_link(&p).map_err(|source| IoError::Write { path: path.to_path_buf(), source })?;
                p = if t.is_absolute() { t } else { p.parent().unwrap_or(Path::new("")).join(t) };
            }
            _ => return Ok(p),
        }
    }
    Err(refused(path, "too many levels of symbolic links".into()))
}

/// Refuse to write `path` when it exists and is not a regular file
/// (device, FIFO, directory, socket). Returns the real target.
pub fn check_writable_target(path: &Path) -> Result<PathBuf, IoError> {
    let target = resolve_output(path)?;
    if let Ok(m) = std::fs::symlink_metadata(&target)
        && !m.is_file()
    {
        {
            let via = if target != path { format!(" (the target of the symbolic link, {})", target.display()) } else { String::new() };
            return Err(refused(path, format!("is {}{via}: refusing to replace it with an output file", kind_of(&m.file_type()))));
        }
    }
    Ok(target)
}

fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => x.dev() == y.dev() && x.ino() == y.ino(),
        _ => false,
    }
}

/// Refuse an output path that is one of the command's inputs (the same
/// file, however spelled or linked). `inputs`: (what it is, path).
pub fn check_output_distinct(output: &Path, inputs: &[(&str, &Path)]) -> Result<(), IoError> {
    for (what, p) in inputs {
        if same_file(output, p) {
            return Err(refused(
                output,
                format!("the output would overwrite the {what} ({}), an input of the same command: choose another output name", p.display()),
            ));
        }
    }
    Ok(())
}

static TMP_COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A temporary name beside `target`, unique in this process.
pub fn temp_path_beside(target: &Path, suffix: &str) -> PathBuf {
    let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let file_name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    dir.join(format!(".{file_name}.tmp{}-{n}{suffix}", std::process::id()))
}

/// Produce a file by `make` (which writes the temporary path it is given)
/// and move it onto `path` only when complete: `path` is checked with
/// [`check_writable_target`] first, symlinks are written through, and on
/// any error (a full disk included) the temporary file is removed and
/// `path` is left as it was. `suffix` is appended to the temporary name
/// (e.g. `.png` when `make` picks the format by extension).
pub fn write_via_temp<E>(path: &Path, suffix: &str, make: impl FnOnce(&Path) -> Result<(), E>, wrap: impl Fn(E) -> IoError) -> Result<(), IoError> {
    let target = check_writable_target(path)?;
    let err = |source| IoError::Write { path: path.to_path_buf(), source };
    let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(err)?;
    let tmp = temp_path_beside(&target, suffix);
    let result = make(&tmp).map_err(&wrap).and_then(|()| {
        if durable_writes() {
            let f = std::fs::File::open(&tmp).map_err(err)?;
            f.sync_all().map_err(err)?;
        }
        move_into_place(&tmp, &target).map_err(err)
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Move the complete temporary file `tmp` onto `target`, in the same
/// folder: a reader of `target` sees the old file or the new one, whole.
///
/// Where `target` exists, the two names are swapped in one step (Linux's
/// `renameat2` with `RENAME_EXCHANGE`) and the old file, now at `tmp`, is
/// removed. A plain `rename` over an existing file makes ext4 (with its
/// default `auto_da_alloc`) start writing the new file's data to the
/// device inside the call: about 0.1 ms per file on the benchmark machine,
/// 0.3 ms under load, which on the gait2392 analyses (34 output files) was a
/// quarter of a re-run. As with `rename`, the data reach the device later
/// unless durable writes are on ([`durable_writes`]). Where the swap is not
/// available (another system or file system, no target yet) this is
/// `rename`. A directory that appeared at `target` after the checks is
/// swapped back and refused, as `rename` refuses it.
pub fn move_into_place(tmp: &Path, target: &Path) -> std::io::Result<()> {
    #[cfg(target_os = "linux")]
    if exchange(tmp, target).is_ok() {
        // `tmp` now names what was at `target`.
        if std::fs::symlink_metadata(tmp).is_ok_and(|m| m.is_dir()) {
            exchange(tmp, target)?;
            return Err(std::io::Error::new(std::io::ErrorKind::IsADirectory, "the output path is a directory"));
        }
        // The new file is in place; an old one that cannot be removed only
        // leaves its temporary name behind.
        let _ = std::fs::remove_file(tmp);
        return Ok(());
    }
    std::fs::rename(tmp, target)
}

/// Swap the directory entries `a` and `b` atomically (both must exist).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::ffi::CString;
    use std::os::unix::ffi::OsStrExt;
    let c = |p: &Path| CString::new(p.as_os_str().as_bytes()).map_err(|_| std::io::Error::from(std::io::ErrorKind::InvalidInput));
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: both paths are NUL-terminated strings that outlive the call;
    // the system call only reads them.
    let r = unsafe { libc::syscall(libc::SYS_renameat2, libc::AT_FDCWD, a.as_ptr(), libc::AT_FDCWD, b.as_ptr(), libc::RENAME_EXCHANGE) };
    if r == 0 { Ok(()) } else { Err(std::io::Error::last_os_error()) }
}

/// Write `bytes` to `path` whole or not at all (temporary file in the same
/// folder, moved onto `path` when complete); see [`write_via_temp`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let p = path.to_path_buf();
    write_via_temp(
        path,
        "",
        |tmp| -> std::io::Result<()> {
            let mut f = std::fs::File::create_new(tmp)?;
            f.write_all(bytes)
        },
        move |source| IoError::Write { path: p.clone(), source },
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_writes_leave_nothing_and_keep_the_old_file() {
        let d = std::env::temp_dir().join(format!("sinew-files-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("a.txt");
        std::fs::write(&p, "old").unwrap();
        let r = write_via_temp(
            &p,
            "",
            |tmp| -> std::io::Result<()> {
                std::fs::write(tmp, "half")?;
                Err(std::io::Error::other("No space left on device"))
            },
            |source| IoError::Write { path: p.clone(), source },
        );
        assert!(r.unwrap_err().to_string().contains("No space left"));
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "no temporary file left");
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "the old file is not left behind");
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn replacing_keeps_other_links_and_never_a_directory() {
        let d = std::env::temp_dir().join(format!("sinew-files-move-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        // A second hard link to the old file keeps the old contents, as
        // with `rename`.
        let (p, link) = (d.join("out.sto"), d.join("kept.sto"));
        std::fs::write(&p, "old").unwrap();
        std::fs::hard_link(&p, &link).unwrap();
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        assert_eq!(std::fs::read_to_string(&link).unwrap(), "old");
        // A directory at the target (appearing after the checks) is refused
        // and left where it was, with its contents; the new file stays at
        // its temporary name for the caller to remove.
        let dir_target = d.join("results");
        std::fs::create_dir_all(&dir_target).unwrap();
        std::fs::write(dir_target.join("inside.txt"), "x").unwrap();
        let tmp = d.join(".results.tmp");
        std::fs::write(&tmp, "new").unwrap();
        let e = move_into_place(&tmp, &dir_target).unwrap_err();
        assert!(matches!(e.kind(), std::io::ErrorKind::IsADirectory | std::io::ErrorKind::DirectoryNotEmpty), "{e}");
        assert!(std::fs::metadata(&dir_target).unwrap().is_dir());
        assert_eq!(std::fs::read_to_string(dir_target.join("inside.txt")).unwrap(), "x");
        assert_eq!(std::fs::read_to_string(&tmp).unwrap(), "new");
        // Without a target the file is simply moved.
        let fresh = d.join("fresh.sto");
        move_into_place(&tmp, &fresh).unwrap();
        assert_eq!(std::fs::read_to_string(&fresh).unwrap(), "new");
        assert!(!tmp.exists());
        let _ = std::fs::remove_dir_all(&d);
    }
}
