//! Output files: `profiles.csv` (one row per bin, `#` header lines with every input
//! parameter, the seed, the version and the units), `summary.json` and, for MD runs that ask,
//! `snapshots.xyz` (extended XYZ). A run's files are written as one [`OutputSet`]: all of them
//! or, if one cannot be written, none (the folder keeps what it had). Single files are written
//! atomically ([`write_atomically`]). Every write goes through a [`Disk`], the file system
//! itself unless a test puts a failing layer in between.

use crate::analysis::{Analysis, BinProfile};
use crate::params::Parameters;
use crate::replica::Snapshot;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// `profiles.csv`: the run's profiles, one row per bin.
pub const PROFILES: &str = "profiles.csv";
/// `summary.json`: the run's summary.
pub const SUMMARY: &str = "summary.json";
/// `snapshots.xyz`: MD snapshot frames, when asked for.
pub const SNAPSHOTS: &str = "snapshots.xyz";
/// The files of a run's output set, in the order they are moved into place.
pub const RUN_FILES: [&str; 3] = [PROFILES, SNAPSHOTS, SUMMARY];

/// What output files are written through: the bytes a writer gives pass through
/// [`Disk::layer`] on their way to the file. [`FileSystem`] passes them on unchanged; a
/// test's layer can fail as a full device does.
pub trait Disk: Sync {
    /// The writer `fill` writes `path`'s bytes into; `file` is the file's own.
    fn layer<'a>(&self, path: &Path, file: &'a mut dyn Write) -> Box<dyn Write + 'a>;
}

/// The file system, with nothing in between.
pub struct FileSystem;

impl Disk for FileSystem {
    fn layer<'a>(&self, _: &Path, file: &'a mut dyn Write) -> Box<dyn Write + 'a> {
        Box::new(file)
    }
}

/// An I/O error with the file it happened to: "writing DIR/summary.json: No space left on
/// device (os error 28)" (its kind kept).
pub fn named(path: &Path) -> impl Fn(io::Error) -> io::Error + '_ {
    move |e| io::Error::new(e.kind(), format!("writing {}: {e}", path.display()))
}

/// Create `path` and write it through `fill`, flushed to the device (`fsync`) before it
/// returns; on failure the partial file is removed.
fn write_file(disk: &dyn Disk, path: &Path, fill: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> io::Result<()> {
    let result = (|| {
        let mut file = BufWriter::new(File::create(path)?);
        {
            let mut w = disk.layer(path, &mut file);
            fill(&mut *w)?;
            w.flush()?;
        }
        file.into_inner().map_err(|e| e.into_error())?.sync_all()
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(path);
    }
    result
}

/// Write `path` through `fill`, atomically (temporary file + rename). An error names the
/// file and keeps the OS error's kind; nothing is left behind but what was there before.
pub fn write_atomically(path: &Path, fill: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> io::Result<()> {
    let tmp = temporary_path(path)
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "output path has no file name"))
        .map_err(named(path))?;
    write_file(&FileSystem, &tmp, fill)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            named(path)(e)
        })
}

/// The temporary file that [`write_atomically`] fills for `path`: a hidden name beside it
/// with this process's id, so that two processes writing one file each fill their own and
/// the last rename wins whole (within a process, one file is written by one writer at a
/// time). `None` for a path without a file name.
pub fn temporary_path(path: &Path) -> Option<PathBuf> {
    let name = path.file_name()?.to_string_lossy();
    Some(path.with_file_name(format!(".{name}.{}.tmp", std::process::id())))
}

/// Files written together into a folder: each into a staging folder beside them
/// (`DIR/.staging`), and only once every one is written are they moved into `DIR`, with the
/// files of an earlier set that this one lacks removed. A failure while writing (a full disk)
/// leaves `DIR` as it was; the moves are renames within one folder's file system, which take
/// no space. An error names the file in `DIR` and keeps the OS error.
pub struct OutputSet<'a> {
    dir: &'a Path,
    staging: PathBuf,
    disk: &'a dyn Disk,
    written: Vec<&'static str>,
}

impl<'a> OutputSet<'a> {
    /// A set for `dir`, written through `disk` (a staging folder left by a failed set is
    /// removed first).
    pub fn begin(dir: &'a Path, disk: &'a dyn Disk) -> io::Result<Self> {
        let staging = dir.join(".staging");
        match std::fs::remove_dir_all(&staging) {
            Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(named(&staging)(e)),
            _ => {}
        }
        std::fs::create_dir(&staging).map_err(named(&staging))?;
        Ok(OutputSet {
            dir,
            staging,
            disk,
            written: Vec::new(),
        })
    }

    /// Write the set's file `name` (one of `known` at [`OutputSet::commit`]).
    pub fn file(&mut self, name: &'static str, fill: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> io::Result<()> {
        let path = self.staging.join(name);
        write_file(self.disk, &path, fill).map_err(named(&self.dir.join(name)))?;
        self.written.push(name);
        Ok(())
    }

    /// Move the written files into the folder, in the order of `known`, and remove those of
    /// `known` the set did not write (an earlier run's).
    pub fn commit(self, known: &[&str]) -> io::Result<()> {
        for name in known {
            let target = self.dir.join(name);
            let result = if self.written.contains(name) {
                std::fs::rename(self.staging.join(name), &target)
            } else {
                match std::fs::remove_file(&target) {
                    Err(e) if e.kind() != io::ErrorKind::NotFound => Err(e),
                    _ => Ok(()),
                }
            };
            result.map_err(named(&target))?;
        }
        Ok(())
    }
}

impl Drop for OutputSet<'_> {
    /// The staging folder goes, whether the set was moved into place or not.
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.staging);
    }
}

/// A column of `profiles.csv` (and of Python's `Result.profiles`): its name and its value
/// in a bin.
pub type ProfileColumn = (&'static str, fn(&BinProfile) -> f64);

/// The numeric columns of `profiles.csv`, in order; the last column, `in_bulk`, marks the
/// bins of the bulk region (docs/OUTPUTS.md says what each is).
pub const PROFILE_COLUMNS: [ProfileColumn; 27] = [
    ("y", |b| b.y),
    ("n", |b| b.n),
    ("u_x", |b| b.u_x),
    ("T", |b| b.temperature),
    ("P_xx", |b| b.p_xx),
    ("P_yy", |b| b.p_yy),
    ("P_zz", |b| b.p_zz),
    ("P_xy", |b| b.p_xy),
    ("q_y", |b| b.q_y),
    ("q_y_sampled", |b| b.q_y_sampled),
    ("P_yy_flux", |b| b.p_yy_flux),
    ("P_xy_flux", |b| b.p_xy_flux),
    ("cooling_rate", |b| b.cooling_rate),
    ("forcing_rate", |b| b.forcing_rate),
    ("exchange_rate", |b| b.exchange_rate),
    ("zeta_star", |b| b.zeta_star),
    ("n0", |b| b.n0),
    ("u0_x", |b| b.u0_x),
    ("T0", |b| b.t0),
    ("chi", |b| b.chi),
    ("q_x", |b| b.q_x),
    ("P0_xx", |b| b.p0_xx),
    ("P0_yy", |b| b.p0_yy),
    ("P0_zz", |b| b.p0_zz),
    ("P0_xy", |b| b.p0_xy),
    ("q0_x", |b| b.q0_x),
    ("q0_y", |b| b.q0_y),
];

/// The column of `profiles.csv` after [`PROFILE_COLUMNS`]: 1 for a bin of the bulk, else 0.
pub const IN_BULK: &str = "in_bulk";

/// `profiles.csv`: `#` lines (title, version, seed, units, the input TOML as given and
/// resolved), then one row per bin.
pub fn profiles(w: &mut dyn Write, params: &Parameters, analysis: &Analysis) -> io::Result<()> {
    let bulk = analysis.bulk.first..=analysis.bulk.last;
    profile_rows(w, params, &analysis.profiles, Some(&bulk), None)
}

/// `profiles.csv` of a run whose samples could not be analysed (`why`, in a header line): the
/// same columns, no bin marked as bulk (a bin no impurity visited has n0 = 0, and T0 and chi
/// are then 0 too: read them with n0).
pub fn unanalysed_profiles(
    w: &mut dyn Write,
    params: &Parameters,
    profiles: &[BinProfile],
    why: &str,
) -> io::Result<()> {
    profile_rows(w, params, profiles, None, Some(why))
}

fn profile_rows(
    w: &mut dyn Write,
    params: &Parameters,
    profiles: &[BinProfile],
    bulk: Option<&std::ops::RangeInclusive<usize>>,
    why: Option<&str>,
) -> io::Result<()> {
    writeln!(
        w,
        "# granseg {} profiles, engine {}, case {}",
        env!("CARGO_PKG_VERSION"),
        params.engine.name(),
        params.case.name()
    )?;
    if let Some(why) = why {
        writeln!(w, "# not analysed: {why}")?;
    }
    writeln!(w, "# seed = {}", params.seed)?;
    writeln!(w, "# {}", params.units())?;
    writeln!(
        w,
        "# q_y, P_yy_flux, P_xy_flux: exact fluxes through the bin boundaries; q_y_sampled: from mid-flight moments; \
         cooling_rate, forcing_rate: per unit (d/2) n T; zeta_star = cooling_rate/nu, nu = n sigma^(d-1) sqrt(2T/m)"
    )?;
    writeln!(w, "# input:")?;
    for line in params.config.to_toml().lines() {
        writeln!(w, "#   {line}")?;
    }
    writeln!(
        w,
        "# resolved input (every default filled in; without the leading \"#   \" a valid input that runs the same simulation):"
    )?;
    for line in params.resolved().to_toml().lines() {
        writeln!(w, "#   {line}")?;
    }
    let mut csv = csv::Writer::from_writer(w);
    let names = PROFILE_COLUMNS.iter().map(|&(name, _)| name);
    csv.write_record(names.chain([IN_BULK]))?;
    for (i, b) in profiles.iter().enumerate() {
        let in_bulk = bulk.is_some_and(|bulk| bulk.contains(&i));
        let values = PROFILE_COLUMNS
            .iter()
            .map(|(_, value)| granseg_theory::number_text(value(b)));
        csv.write_record(values.chain([u8::from(in_bulk).to_string()]))?;
    }
    csv.flush()
}

/// `summary.json` (pretty JSON) of a run's summary.
pub fn summary(w: &mut dyn Write, summary: &impl serde::Serialize) -> io::Result<()> {
    serde_json::to_writer_pretty(&mut *w, summary)?;
    writeln!(w)
}

/// `snapshots.xyz`: one extended-XYZ frame per snapshot, as OVITO reads it. The comment
/// line holds the cell (`Lattice`, `Origin`: y from −L_y/2), the periodic axes (`pbc`), the
/// time and the units; each particle line is species (G gas, I impurity), position,
/// velocity and radius. In d = 2 the cell's third vector is a unit length along z.
pub fn snapshots(w: &mut dyn Write, params: &Parameters, snapshots: &[Snapshot]) -> io::Result<()> {
    for s in snapshots {
        write_frame(w, params, s)?;
    }
    Ok(())
}

fn write_frame(w: &mut dyn Write, params: &Parameters, s: &Snapshot) -> io::Result<()> {
    let [lx, ly, lz] = s.lengths;
    let lz = if lz > 0.0 { lz } else { 1.0 };
    let flag = |p: bool| if p { "T" } else { "F" };
    writeln!(w, "{}", s.particles.len())?;
    writeln!(
        w,
        "Lattice=\"{lx} 0 0 0 {ly} 0 0 0 {lz}\" Origin=\"0 {} 0\" pbc=\"{} {} {}\" \
         Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1 Time={} seed={} \
         units=\"sigma=m=1, velocities in sqrt(T-/m), time in mean free times lambda/sqrt(8T-/(pi m))\" \
         program=\"granseg {}\"",
        -0.5 * ly,
        flag(s.periodic[0]),
        flag(s.periodic[1]),
        flag(s.periodic[2]),
        s.time,
        params.seed,
        env!("CARGO_PKG_VERSION"),
    )?;
    for p in &s.particles {
        let species = if p.kind == 0 { "G" } else { "I" };
        writeln!(
            w,
            "{species} {} {} {} {} {} {} {}",
            p.r[0], p.r[1], p.r[2], p.v[0], p.v[1], p.v[2], p.radius
        )?;
    }
    Ok(())
}

/// An exclusive lock (`flock`), held while the value lives: one process at a time writes a
/// folder's run, or runs a sweep's point. The operating system releases it when the process
/// ends, however it ends, so a killed run leaves no stale lock.
#[derive(Debug)]
pub struct Lock {
    file: File,
    /// The lock file, removed when the lock is dropped (none for a folder's own lock).
    path: Option<std::path::PathBuf>,
}

impl Lock {
    /// Lock the folder `dir` itself (no file is written into it), or `None` if another
    /// process holds it. A folder removed (or replaced) between opening and locking it, by
    /// the holder before, is an error of kind `NotFound`: create it again and retry.
    pub fn folder(dir: &Path) -> io::Result<Option<Lock>> {
        let file = File::open(dir).map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", dir.display())))?;
        let Some(file) = Self::try_lock(file, dir)? else {
            return Ok(None);
        };
        if !same_file(&file, dir) {
            return Err(io::Error::new(
                io::ErrorKind::NotFound,
                format!("{}: removed while it was being locked", dir.display()),
            ));
        }
        Ok(Some(Lock { file, path: None }))
    }

    /// Take the lock file `path` (created if missing), or `None` if another process holds
    /// it. A lock file is removed by its holder when done; a file that was removed (or
    /// replaced) between opening and locking it is opened again.
    pub fn file(path: &Path) -> io::Result<Option<Lock>> {
        Self::file_with(path, false)
    }

    /// [`Lock::file`], waiting for another holder to let go.
    pub fn file_waiting(path: &Path) -> io::Result<Lock> {
        Ok(Self::file_with(path, true)?.expect("a waiting lock is taken"))
    }

    fn file_with(path: &Path, wait: bool) -> io::Result<Option<Lock>> {
        loop {
            let file = std::fs::OpenOptions::new()
                .create(true)
                .truncate(false)
                .write(true)
                .open(path)
                .map_err(|e| io::Error::new(e.kind(), format!("{}: {e}", path.display())))?;
            let file = if wait {
                file.lock()
                    .map_err(|e| io::Error::new(e.kind(), format!("{}: cannot be locked: {e}", path.display())))?;
                file
            } else {
                let Some(file) = Self::try_lock(file, path)? else {
                    return Ok(None);
                };
                file
            };
            if same_file(&file, path) {
                return Ok(Some(Lock {
                    file,
                    path: Some(path.to_path_buf()),
                }));
            }
        }
    }

    fn try_lock(file: File, path: &Path) -> io::Result<Option<File>> {
        match file.try_lock() {
            Ok(()) => Ok(Some(file)),
            Err(std::fs::TryLockError::WouldBlock) => Ok(None),
            Err(std::fs::TryLockError::Error(e)) => Err(io::Error::new(
                e.kind(),
                format!("{}: cannot be locked: {e}", path.display()),
            )),
        }
    }
}

/// Whether `path` still names the open `file`.
fn same_file(file: &File, path: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        match (file.metadata(), std::fs::metadata(path)) {
            (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
            _ => false,
        }
    }
    #[cfg(not(unix))]
    {
        let _ = (file, path);
        true
    }
}

impl Drop for Lock {
    fn drop(&mut self) {
        // Removed while still held: a process that opened it meanwhile finds it gone and
        // opens the path again.
        if let Some(path) = &self.path {
            let _ = std::fs::remove_file(path);
        }
        let _ = self.file.unlock();
    }
}
