//! One study output folder, one run: an advisory lock (the operating
//! system's `flock`, through `std::fs::File::try_lock`) held for the whole
//! run, so a second run on the same folder stops at once with a clear error
//! instead of deleting the first run's partial folders.
//!
//! A whole-study run takes `.sinew.lock` exclusively. A shard run (`--shard
//! K/N`) takes it shared, so the shards of one study run side by side, plus
//! `.sinew-shard-K-of-N.lock` exclusively, so the same shard never runs
//! twice at once. Locks end with the process, however it ends (a killed run
//! leaves no stale lock).

use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};

use crate::PipelineError;

/// Held locks; dropping it releases them.
#[derive(Debug)]
pub struct OutputLock {
    _files: Vec<File>,
    pub paths: Vec<PathBuf>,
}

fn open(path: &Path) -> Result<File, PipelineError> {
    OpenOptions::new()
        .create(true)
        .truncate(false)
        .read(true)
        .write(true)
        .open(path)
        .map_err(|e| PipelineError::Output { file: path.to_path_buf(), msg: format!("cannot open the lock file: {e}") })
}

fn busy(path: &Path, root: &Path) -> PipelineError {
    PipelineError::Locked {
        file: path.to_path_buf(),
        msg: format!("another `sinew run` is writing into {} (it holds this lock); wait for it to finish, or give this run another output_dir", root.display()),
    }
}

/// Lock `output_root` for a run of the whole study (`shard` None) or of
/// shard `(k, n)`.
pub fn lock_output(output_root: &Path, shard: Option<(usize, usize)>) -> Result<OutputLock, PipelineError> {
    std::fs::create_dir_all(output_root).map_err(|e| PipelineError::Output { file: output_root.to_path_buf(), msg: e.to_string() })?;
    let main = output_root.join(".sinew.lock");
    let f = open(&main)?;
    let r = match shard {
        None => f.try_lock(),
        Some(_) => f.try_lock_shared(),
    };
    match r {
        Ok(()) => {}
        Err(TryLockError::WouldBlock) => return Err(busy(&main, output_root)),
        Err(TryLockError::Error(e)) => {
            return Err(PipelineError::Output { file: main, msg: format!("cannot lock: {e}") });
        }
    }
    let mut files = vec![f];
    let mut paths = vec![main];
    if let Some((k, n)) = shard {
        let p = output_root.join(format!(".sinew-shard-{k}-of-{n}.lock"));
        let g = open(&p)?;
        match g.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(busy(&p, output_root)),
            Err(TryLockError::Error(e)) => {
                return Err(PipelineError::Output { file: p, msg: format!("cannot lock: {e}") });
            }
        }
        files.push(g);
        paths.push(p);
    }
    Ok(OutputLock { _files: files, paths })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// After a release, another test thread's fork (before its exec) may
    /// hold a copy of the descriptor for a moment: retry briefly.
    fn eventually(root: &Path, shard: Option<(usize, usize)>) -> OutputLock {
        for _ in 0..200 {
            if let Ok(l) = lock_output(root, shard) {
                return l;
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        lock_output(root, shard).unwrap()
    }

    #[test]
    fn a_second_run_is_refused_and_shards_coexist() {
        let d = std::env::temp_dir().join(format!("sinew-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        let a = eventually(&d, None);
        let e = lock_output(&d, None).unwrap_err();
        assert!(matches!(e, PipelineError::Locked { .. }) && e.to_string().contains("another `sinew run`"), "{e}");
        assert!(lock_output(&d, Some((1, 2))).is_err(), "a shard waits for a whole run");
        drop(a);
        let s1 = eventually(&d, Some((1, 2)));
        let s2 = eventually(&d, Some((2, 2)));
        assert!(lock_output(&d, Some((1, 2))).is_err(), "the same shard twice");
        assert!(lock_output(&d, None).is_err(), "a whole run waits for the shards");
        drop((s1, s2));
        let _all = eventually(&d, None);
        let _ = std::fs::remove_dir_all(&d);
    }
}
