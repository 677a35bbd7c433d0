//! Where results go: whole or not at all. A file goes to a temporary in the
//! same folder and is renamed over its target (written through a symlink to
//! what it points at); an `--out DIR` run goes to a temporary sibling folder
//! renamed into place at the end. Outputs that would overwrite an input, a
//! device or a folder are refused before any work starts. Temporaries are
//! registered so that SIGINT, SIGTERM or an internal error removes them;
//! those a run killed outright (SIGKILL, a power cut) left are swept by
//! the next run that writes the same output (their process is gone).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{anyhow, bail, Context, Result};

/// Temporary files and folders that exist now, removed on a signal.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Each `--out` folder's temporary sibling and the folder, so that an error
/// about a file in the one names it in the other, where the user looks.
static STAGED: Mutex<Vec<(String, String)>> = Mutex::new(Vec::new());

/// `message` with every staged folder's temporary name put back as the
/// `--out` folder the user gave.
pub fn as_user_named(message: &str) -> String {
    let mut text = message.to_string();
    if let Ok(staged) = STAGED.lock() {
        for (staging, target) in staged.iter().rev() {
            text = text.replace(staging, target);
        }
    }
    text
}

/// The file that marks a folder as an fsid result (so that a later run may
/// replace it), and lists the files fsid wrote there: a file that is not on
/// the list is someone else's, and the folder is then never replaced.
const MARKER: &str = ".fsid-result";
/// The marker's first line; the files written follow, one relative path a line.
const MANIFEST: &str = "written by fsid; its files:";
/// Files of results written before the marker existed.
const RESULT_FILES: [&str; 2] = ["validate.json", "kpis.json"];

fn register(path: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.push(path.to_path_buf());
    }
}

fn unregister(path: &Path) {
    if let Ok(mut t) = TEMPORARIES.lock() {
        t.retain(|p| p != path);
    }
}

/// The temporary `.{base}.{pid}.tmp` (and its `.old`) of `dir` for this process.
fn temporary(dir: &Path, base: &str) -> PathBuf {
    dir.join(format!(".{base}.{}.tmp", std::process::id()))
}

/// Removes the temporaries of `base` in `dir` that a killed run left: those
/// of a process id that no process has now.
fn sweep_stale(dir: &Path, base: &str) {
    let prefix = format!(".{base}.");
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = name.strip_prefix(&prefix) else {
            continue;
        };
        let pid = rest
            .strip_suffix(".tmp")
            .or_else(|| rest.strip_suffix(".old"))
            .and_then(|p| p.parse::<u32>().ok());
        let Some(pid) = pid else { continue };
        if pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        let path = entry.path();
        let _ = if path.is_dir() {
            std::fs::remove_dir_all(&path)
        } else {
            std::fs::remove_file(&path)
        };
    }
}

/// Remove every temporary that exists now (on a signal or an internal error).
pub fn remove_temporaries() {
    let Ok(t) = TEMPORARIES.try_lock() else {
        return;
    };
    for p in t.iter() {
        if p.is_dir() {
            let _ = std::fs::remove_dir_all(p);
        } else {
            let _ = std::fs::remove_file(p);
        }
    }
}

/// On SIGINT or SIGTERM: the temporaries removed, exit 130 or 143 (128 + the signal).
pub fn install_signal_handler() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(signal) = signals.forever().next() {
            remove_temporaries();
            fmi::worker::kill_workers();
            eprintln!("interrupted: nothing half-written is left");
            std::process::exit(128 + signal);
        }
    });
}

/// Refuse an output that is one of the inputs, a device or a folder (for a
/// file output), before any work starts.
pub fn check_file_output(output: &Path, inputs: &[&Path]) -> Result<()> {
    let name = output.display();
    if let Ok(meta) = std::fs::metadata(output) {
        if meta.is_dir() {
            bail!("{name}: is a folder; give the name of a file to write");
        }
        if !meta.is_file() {
            bail!("{name}: is not a regular file (a device?); fsid writes only regular files");
        }
    }
    check_not_input(output, inputs)
}

/// Refuse an output (file or folder) that is, or holds, one of the inputs.
pub fn check_not_input(output: &Path, inputs: &[&Path]) -> Result<()> {
    let Ok(out) = std::fs::canonicalize(output) else {
        return Ok(());
    };
    for input in inputs {
        if let Ok(i) = std::fs::canonicalize(input) {
            if i == out || (out.is_dir() && i.starts_with(&out)) {
                bail!(
                    "{}: is the input {}; writing there would destroy it: give another output",
                    output.display(),
                    input.display()
                );
            }
        }
    }
    Ok(())
}

/// Where a write to `path` really lands: a symlink's target, so that the link stays.
fn write_target(path: &Path) -> PathBuf {
    match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => std::fs::canonicalize(path)
            .or_else(|_| std::fs::read_link(path))
            .unwrap_or_else(|_| path.to_path_buf()),
        _ => path.to_path_buf(),
    }
}

/// Write `bytes` to `path` through a temporary file in the same folder, so
/// that a failure never leaves a partial file.
pub fn write_file_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let shown = path.display();
    let target = write_target(path);
    if let Ok(meta) = std::fs::metadata(&target) {
        if meta.is_dir() {
            bail!("{shown}: is a folder; give the name of a file to write");
        }
        if !meta.is_file() {
            bail!("{shown}: is not a regular file (a device?); fsid writes only regular files");
        }
    }
    let dir = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = target
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    sweep_stale(dir, &name);
    let tmp = temporary(dir, &name);
    register(&tmp);
    let write = || -> Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, &target)?;
        Ok(())
    };
    let result = write();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    unregister(&tmp);
    result.with_context(|| format!("{shown}: cannot write"))
}

/// A name made from data (a zone) made safe as part of a file name: letters,
/// digits, `-` and `_` kept, anything else (`/`, `..`, spaces) as `_`.
pub fn file_stem(name: &str) -> String {
    let safe: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if safe.is_empty() {
        "_".into()
    } else {
        safe
    }
}

/// An `--out DIR` being written: a temporary sibling folder until
/// [`OutDir::finish`] renames it into place.
pub struct OutDir {
    target: PathBuf,
    staging: PathBuf,
}

impl OutDir {
    /// Refuse a DIR that is a file, or a folder holding something that is not
    /// an fsid result; make the temporary sibling.
    pub fn begin(target: &Path) -> Result<OutDir> {
        let name = target.display();
        if target.exists() {
            if !target.is_dir() {
                bail!("{name}: is a file, not a folder; give a folder to write into");
            }
            replaceable(target)?;
        }
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent)
            .with_context(|| format!("{}: cannot create the folder", parent.display()))?;
        let base = target
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .ok_or_else(|| anyhow!("{name}: not a folder name"))?;
        sweep_stale(parent, &base);
        let staging = temporary(parent, &base);
        let _ = std::fs::remove_dir_all(&staging);
        register(&staging);
        if let Ok(mut staged) = STAGED.lock() {
            staged.push((staging.display().to_string(), target.display().to_string()));
        }
        std::fs::create_dir(&staging)
            .with_context(|| format!("{}: cannot create the folder", staging.display()))?;
        Ok(OutDir {
            target: target.to_path_buf(),
            staging,
        })
    }

    /// The folder to write into now.
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// Put the finished folder in place of DIR (the old one removed only now).
    pub fn finish(self) -> Result<()> {
        let name = self.target.display();
        write_manifest(&self.staging)
            .with_context(|| format!("{}: cannot write", self.staging.display()))?;
        let old = self.staging.with_extension("old");
        if self.target.exists() {
            std::fs::rename(&self.target, &old)
                .with_context(|| format!("{name}: cannot replace the folder"))?;
        }
        std::fs::rename(&self.staging, &self.target)
            .with_context(|| format!("{name}: cannot put the results in place"))?;
        unregister(&self.staging);
        let _ = std::fs::remove_dir_all(&old);
        Ok(())
    }
}

impl Drop for OutDir {
    /// A run that failed leaves DIR as it was and no temporary.
    fn drop(&mut self) {
        if self.staging.exists() {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
        unregister(&self.staging);
    }
}

/// Refuses to replace a folder unless it is empty or an fsid result holding
/// only files fsid wrote (a result folder from before the list, or with
/// only `validate.json`/`kpis.json` as its mark, is taken as fsid's whole).
fn replaceable(dir: &Path) -> Result<()> {
    let name = dir.display();
    let files = files_under(dir).with_context(|| format!("{name}: cannot read"))?;
    if files.is_empty() {
        return Ok(());
    }
    let marker = std::fs::read_to_string(dir.join(MARKER)).ok();
    let Some(marker) = marker else {
        if RESULT_FILES.iter().any(|f| dir.join(f).is_file()) {
            return Ok(());
        }
        bail!("{name}: holds files that are not an fsid result; give another --out or empty it");
    };
    let mut lines = marker.lines();
    if lines.next() != Some(MANIFEST) {
        return Ok(());
    }
    let written: std::collections::BTreeSet<&str> = lines.collect();
    match files
        .iter()
        .find(|f| f.as_str() != MARKER && !written.contains(f.as_str()))
    {
        Some(foreign) => bail!(
            "{name}: holds {foreign}, which fsid did not write; move it out or give another --out"
        ),
        None => Ok(()),
    }
}

/// Lists what fsid put in `staging`, as the folder's marker.
fn write_manifest(staging: &Path) -> std::io::Result<()> {
    let mut text = format!("{MANIFEST}\n");
    for f in files_under(staging)? {
        if f != MARKER {
            text.push_str(&f);
            text.push('\n');
        }
    }
    std::fs::write(staging.join(MARKER), text)
}

/// Every file and link under `dir`, as paths relative to it with `/`, sorted.
fn files_under(dir: &Path) -> std::io::Result<Vec<String>> {
    fn walk(dir: &Path, prefix: &str, out: &mut Vec<String>) -> std::io::Result<()> {
        for entry in std::fs::read_dir(dir)? {
            let entry = entry?;
            let rel = format!("{prefix}{}", entry.file_name().to_string_lossy());
            if entry.file_type()?.is_dir() {
                walk(&entry.path(), &format!("{rel}/"), out)?;
            } else {
                out.push(rel);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, "", &mut out)?;
    out.sort();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zone_names_cannot_leave_the_folder() {
        assert_eq!(file_stem("living"), "living");
        assert_eq!(file_stem("/abs/path"), "_abs_path");
        assert_eq!(file_stem("../../x"), "______x");
        assert_eq!(file_stem(""), "_");
    }

    #[test]
    fn a_symlink_is_written_through_to_its_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("real.json");
        let link = dir.path().join("link.json");
        std::fs::write(&target, "old").unwrap();
        std::os::unix::fs::symlink(&target, &link).unwrap();
        write_file_atomic(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "new");
    }

    #[test]
    fn folders_devices_and_inputs_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("data.csv");
        std::fs::write(&input, "time\n").unwrap();
        let e = check_file_output(&input, &[&input]).unwrap_err();
        assert!(e.to_string().contains("is the input"), "{e}");
        let e = check_file_output(dir.path(), &[]).unwrap_err();
        assert!(e.to_string().contains("is a folder"), "{e}");
        let e = check_file_output(Path::new("/dev/null"), &[]).unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        assert!(write_file_atomic(Path::new("/dev/null"), b"x").is_err());
    }

    /// What a killed run left (its process gone) is swept by the next
    /// write of the same output; a live process's temporary is kept.
    #[test]
    fn a_killed_runs_temporaries_are_swept_by_the_next() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        // A process id no process has: past the kernel's largest.
        let max: u32 = std::fs::read_to_string("/proc/sys/kernel/pid_max")
            .map_or(4_194_304, |s| s.trim().parse().unwrap());
        let dead = max + 1;
        std::fs::write(d.join(format!(".e.csv.{dead}.tmp")), "half").unwrap();
        std::fs::create_dir(d.join(format!(".rep.{dead}.tmp"))).unwrap();
        std::fs::create_dir(d.join(format!(".rep.{dead}.old"))).unwrap();
        // A live run's (pid 1 always runs), and another output's.
        std::fs::write(d.join(".e.csv.1.tmp"), "being written").unwrap();
        std::fs::write(d.join(format!(".other.csv.{dead}.tmp")), "not ours").unwrap();
        write_file_atomic(&d.join("e.csv"), b"t\n").unwrap();
        OutDir::begin(&d.join("rep")).unwrap().finish().unwrap();
        let mut left: Vec<String> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(
            left,
            [
                ".e.csv.1.tmp".to_string(),
                format!(".other.csv.{dead}.tmp"),
                "e.csv".into(),
                "rep".into()
            ]
        );
    }

    /// A folder is replaced only when it is done, and only if it is an fsid result.
    #[test]
    fn an_out_folder_is_replaced_whole() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("rep");
        let first = OutDir::begin(&out).unwrap();
        std::fs::write(first.path().join("validate.json"), "old").unwrap();
        std::fs::write(first.path().join("old.svg"), "old").unwrap();
        first.finish().unwrap();
        let staged = OutDir::begin(&out).unwrap();
        std::fs::write(staged.path().join("validate.json"), "new").unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join("validate.json")).unwrap(),
            "old"
        );
        staged.finish().unwrap();
        assert_eq!(
            std::fs::read_to_string(out.join("validate.json")).unwrap(),
            "new"
        );
        assert!(!out.join("old.svg").exists());
        // A failed run (dropped) leaves the folder as it was and no temporary.
        let failed = OutDir::begin(&out).unwrap();
        std::fs::write(failed.path().join("validate.json"), "half").unwrap();
        drop(failed);
        assert_eq!(
            std::fs::read_to_string(out.join("validate.json")).unwrap(),
            "new"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
        // Someone's own folder is never replaced.
        let mine = dir.path().join("mine");
        std::fs::create_dir(&mine).unwrap();
        std::fs::write(mine.join("thesis.tex"), "!").unwrap();
        assert!(OutDir::begin(&mine).is_err());
        // Nor is a result to which someone added a file of their own.
        std::fs::write(out.join("notes.txt"), "mine").unwrap();
        let e = OutDir::begin(&out).err().unwrap().to_string();
        assert!(
            e.contains("holds notes.txt, which fsid did not write"),
            "{e}"
        );
        assert!(out.join("notes.txt").exists());
    }
}
