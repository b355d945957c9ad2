//! The certified extraction shared by `tp extract`, `tp boolean` and
//! `tp csg`: its options, the run with progress and Ctrl-C, the atomic
//! write of the mesh, and the report.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context as _, Result};
use clap::Args;
use tp_field::exec::{Cancel, Exec};
use tp_field::io;
use tp_octree::{Certificate, Eps, OctreeError};
use tp_ops::{BooleanError, Options, Solid};

use crate::progress::Progress;
use crate::report::{print_json, table, CertificateJson};

/// The options of every certified extraction (`extract`, `boolean`,
/// `csg`).
#[derive(Args)]
pub struct CertifyArgs {
    /// Output mesh (format by extension: obj, stl, ply, gltf, glb).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Hausdorff tolerance in world units: every surface cell is at most
    /// this large.
    #[arg(long, value_name = "E", conflicts_with = "eps_rel")]
    pub eps: Option<f64>,
    /// Hausdorff tolerance as a fraction of the diagonal of the solid's
    /// bounds, a number or a fraction such as `1/512` (default 1/64 when
    /// neither is given).
    #[arg(long, value_name = "R", value_parser = parse_fraction)]
    pub eps_rel: Option<f64>,
    /// Deepest subdivision level (default: the eps level plus 10, at most
    /// 18); cells still failing there are reported as uncertified.
    #[arg(long, value_name = "D")]
    pub max_depth: Option<u32>,
    /// The box to subdivide, for a solid whose field gives no bounds (an
    /// indefinite quadric, a polynomial, an offset of a CSG tree): its
    /// lowest and highest corners.
    #[arg(long, num_args = 6, allow_negative_numbers = true, value_names = ["X0", "Y0", "Z0", "X1", "Y1", "Z1"])]
    pub domain: Option<Vec<f64>>,
    /// Stop with an error instead of creating more cells than this.
    #[arg(long, value_name = "N", default_value_t = 40_000_000)]
    pub max_cells: usize,
    #[command(flatten)]
    pub memory: crate::budget::MemoryArgs,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Creases whose surface normals differ by more than this angle
    /// (degrees) get vertices on them, inside certified cells and on their
    /// faces, wherever the certificate allows (default 30; for `tp remesh`,
    /// edges turning by more are creases whose vertices stay, default 45).
    #[arg(long, value_name = "DEG")]
    pub feature_angle: Option<f64>,
    /// Keep every cell's plain polygon: no vertices placed on creases and
    /// corners (sharp edges come out chamfered).
    #[arg(long)]
    pub no_features: bool,
    /// Size every surface cell by eps: no larger cells where the surface
    /// lies in one plane (more triangles on flat faces, the same bound).
    #[arg(long)]
    pub no_flat_cells: bool,
    /// Write the output even when it is one of the inputs (the same file,
    /// also through links), which is refused otherwise.
    #[arg(long)]
    pub force: bool,
    /// No progress on stderr (a bar on a terminal, else a plain line every
    /// 5 s).
    #[arg(long, short)]
    pub quiet: bool,
    /// Print one JSON object: `certified`, `uncertified_cells`,
    /// `hausdorff_bound`, `leaf_cells`, `max_depth_reached`, `seconds`, the
    /// certificate's details, `warnings`, and `mesh` with the keys of
    /// `tp info --json`.
    #[arg(long)]
    pub json: bool,
}

/// Exit code when the mesh was written but is not certified.
pub const EXIT_UNCERTIFIED: u8 = 3;

/// Exit code when Ctrl-C (SIGINT) or SIGTERM stopped the run: the shell's
/// 128 + SIGINT. Nothing was written and no temporary file is left.
pub const EXIT_CANCELLED: u8 = 130;

/// A number (`0.002`) or a fraction of two numbers (`1/512`).
fn parse_fraction(s: &str) -> Result<f64, NotANumber> {
    let num = |t: &str| {
        t.trim().parse::<f64>().map_err(|reason| NotANumber {
            text: t.to_string(),
            reason,
        })
    };
    match s.split_once('/') {
        Some((a, b)) => Ok(num(a)? / num(b)?),
        None => num(s),
    }
}

/// A part of `--eps-rel` that does not parse as a number.
#[derive(Debug)]
pub struct NotANumber {
    text: String,
    reason: std::num::ParseFloatError,
}

impl std::fmt::Display for NotANumber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}` is not a number ({})", self.text, self.reason)
    }
}

impl std::error::Error for NotANumber {}

/// The `--domain` box: six finite numbers, each low corner below the high.
pub fn domain_of(domain: Option<&[f64]>) -> Result<Option<tp_field::Aabb>> {
    let Some(d) = domain else { return Ok(None) };
    let [x0, y0, z0, x1, y1, z1] = d else {
        bail!("--domain takes six numbers: X0 Y0 Z0 X1 Y1 Z1");
    };
    let (lo, hi) = (
        tp_field::DVec3::new(*x0, *y0, *z0),
        tp_field::DVec3::new(*x1, *y1, *z1),
    );
    if !(lo.is_finite() && hi.is_finite() && lo.cmplt(hi).all()) {
        bail!("--domain must be finite with X0 < X1, Y0 < Y1, Z0 < Z1, got {lo} .. {hi}");
    }
    Ok(Some(tp_field::Aabb::new(lo, hi)))
}

fn eps_of(eps: Option<f64>, eps_rel: Option<f64>) -> Result<Eps> {
    Ok(match (eps, eps_rel) {
        (Some(e), _) => {
            if !(e.is_finite() && e > 0.0) {
                bail!("--eps must be a finite positive length, got {e}");
            }
            Eps::Absolute(e)
        }
        (None, Some(r)) => {
            if !(r.is_finite() && r > 0.0 && r <= 1.0) {
                bail!("--eps-rel must be a fraction in (0, 1], got {r}");
            }
            Eps::Relative(r)
        }
        (None, None) => Eps::Relative(1.0 / 64.0),
    })
}

/// Checks a mesh output path before any work is done: a known mesh
/// format, then [`check_destination`].
pub fn check_output(output: &Path, inputs: &[&str], force: bool) -> Result<()> {
    if !output.is_dir() && io::Format::from_path(output).is_none() {
        let extension = output.extension().map(|e| e.to_string_lossy().into_owned());
        return Err(io::WriteError::UnknownFormat {
            path: output.to_path_buf(),
            extension,
        }
        .into());
    }
    check_destination(output, inputs, force)
}

/// Checks an output path before any work is done: not a directory, in a
/// directory that exists and takes new files (a temporary file is created
/// there and removed), and not one of `inputs` (the same file, also
/// through links; built-in `@NAME` inputs are no files) unless `force`.
pub fn check_destination(output: &Path, inputs: &[&str], force: bool) -> Result<()> {
    if output.is_dir() {
        bail!(
            "{}: is a directory; give a file name such as part.obj",
            output.display()
        );
    }
    let dir = output
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if !dir.is_dir() {
        bail!("{}: no such directory", dir.display());
    }
    let probe = Staged::new(output)?;
    let created = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(probe.path());
    if let Err(e) = created {
        if e.kind() != std::io::ErrorKind::AlreadyExists {
            bail!("{}: cannot write files there ({e})", dir.display());
        }
    }
    drop(probe);
    let files: Vec<&Path> = inputs
        .iter()
        .filter(|i| !i.starts_with('@'))
        .map(Path::new)
        .collect();
    refuse_input_as_output(output, &files, force)
}

/// Refuses an output that is one of the `inputs` (the same file, also
/// through links), unless `force`.
fn refuse_input_as_output(output: &Path, inputs: &[&Path], force: bool) -> Result<()> {
    match inputs.iter().find(|i| same_file(i, output)) {
        Some(input) if !force => bail!(
            "{}: the output is the input {}; give another output (or --force to overwrite it)",
            output.display(),
            input.display()
        ),
        _ => Ok(()),
    }
}

/// Whether `a` and `b` name the same existing file (through links too).
/// On Unix by device and inode, which also catches hard links.
#[cfg(unix)]
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt as _;
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(ma), Ok(mb)) => (ma.dev(), ma.ino()) == (mb.dev(), mb.ino()),
        _ => false,
    }
}

/// Whether `a` and `b` name the same existing file (through links too).
#[cfg(not(unix))]
fn same_file(a: &Path, b: &Path) -> bool {
    matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(x), Ok(y)) if x == y)
}

/// Writes `mesh` to a temporary file beside `path` and renames it, so a
/// failure never leaves a half-written output. The temporary name is
/// short (`.tp-PID.tmp.EXT`), whatever the length of the output's.
pub fn write_atomically(path: &Path, mesh: &tp_field::Mesh) -> Result<()> {
    write_unless_cancelled(path, mesh, &Cancel::new()).map(|_| ())
}

/// [`write_atomically`], unless `cancel` fires before the rename: then the
/// temporary file is removed, `path` is left as it was, and the answer is
/// `false`.
pub fn write_unless_cancelled(path: &Path, mesh: &tp_field::Mesh, cancel: &Cancel) -> Result<bool> {
    let staged = Staged::new(path)?;
    io::write_mesh(staged.path(), mesh).with_context(|| format!("writing {}", path.display()))?;
    if cancel.is_cancelled() {
        return Ok(false);
    }
    staged.commit()?;
    Ok(true)
}

/// A file written beside its destination under a short temporary name
/// (`.tp-PID.tmp.EXT`, the extension kept last so writers pick the
/// format) and renamed over it by [`Staged::commit`]: a failure or a
/// cancellation never leaves a half-written output or loses the file that
/// was there. Dropped uncommitted, the temporary file is removed.
pub struct Staged {
    tmp: PathBuf,
    dest: PathBuf,
    done: bool,
}

impl Staged {
    /// A staged file for `dest`.
    ///
    /// # Errors
    /// When `dest` has no file name.
    pub fn new(dest: &Path) -> Result<Staged> {
        if dest.file_name().is_none() {
            bail!("{}: not a file path", dest.display());
        }
        let mut name = std::ffi::OsString::from(format!(".tp-{}.tmp", std::process::id()));
        if let Some(ext) = dest.extension() {
            name.push(".");
            name.push(ext);
        }
        Ok(Staged {
            tmp: dest.with_file_name(name),
            dest: dest.to_path_buf(),
            done: false,
        })
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.tmp
    }

    /// Renames the written file over the destination.
    ///
    /// # Errors
    /// When the rename fails (the temporary file is then removed).
    pub fn commit(mut self) -> Result<()> {
        std::fs::rename(&self.tmp, &self.dest)
            .with_context(|| format!("writing {}", self.dest.display()))?;
        self.done = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.done {
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// A token cancelled by Ctrl-C (SIGINT/SIGTERM), for the library's
/// cancellation, so the extraction stops between cells and nothing
/// half-written is left. If the handler cannot be installed the token
/// simply never fires.
pub fn cancel_on_ctrl_c() -> Cancel {
    static TOKEN: std::sync::OnceLock<Cancel> = std::sync::OnceLock::new();
    TOKEN
        .get_or_init(|| {
            let token = Cancel::new();
            let handler = token.clone();
            let _ = ctrlc::set_handler(move || handler.cancel());
            token
        })
        .clone()
}

/// The exit of a command whose work came back cancelled: an error when its
/// memory budget stopped it (`what` names the job), else the user did
/// (Ctrl-C or SIGTERM; nothing was written).
pub fn stopped(exec: &Exec, what: &str) -> Result<ExitCode> {
    if let Some(m) = exec.memory_exceeded() {
        return Err(crate::budget::exceeded(what, m));
    }
    eprintln!("tp: cancelled (Ctrl-C or SIGTERM); nothing was written");
    Ok(ExitCode::from(EXIT_CANCELLED))
}

/// The execution context of a command: `threads` workers (rayon's global
/// pool for `None`), progress shown by `progress`, within the memory
/// budget of `memory`.
pub fn exec_with_bar(
    threads: Option<usize>,
    progress: &Progress,
    memory: &crate::budget::MemoryArgs,
) -> Result<Exec> {
    let sink = progress.clone();
    let exec = Exec::with_optional_threads(threads)
        .context("cannot start worker threads")?
        .with_progress(move |f| sink.set(f));
    Ok(memory.apply(exec))
}

/// The feature angle of the command line, `None` with `--no-features`.
fn feature_angle_of(a: &CertifyArgs) -> Result<Option<f64>> {
    let angle = a.feature_angle.unwrap_or(tp_octree::DEFAULT_FEATURE_ANGLE);
    if !(angle > 0.0 && angle < 180.0) {
        bail!("--feature-angle must be between 0 and 180 degrees, got {angle}");
    }
    Ok((!a.no_features).then_some(angle))
}

/// The options of a run from the command line, with its progress bar
/// (labelled `what`) and the Ctrl-C/SIGTERM token its `exec` holds.
pub fn options_of(a: &CertifyArgs, what: &str) -> Result<(Options, Progress, Cancel)> {
    let eps = eps_of(a.eps, a.eps_rel)?;
    let bar = Progress::new(what, a.quiet);
    let cancel = cancel_on_ctrl_c();
    let exec = exec_with_bar(a.threads, &bar, &a.memory)?.with_cancel(cancel.clone());
    let config = Options {
        eps,
        domain: domain_of(a.domain.as_deref())?,
        max_depth: a.max_depth,
        max_cells: a.max_cells,
        exec,
        feature_angle: feature_angle_of(a)?,
        flat_cells: !a.no_flat_cells,
    };
    Ok((config, bar, cancel))
}

/// Runs the certified extraction of `solid` (its label names it in
/// errors) with the command-line options, writes the mesh atomically,
/// prints the certificate (JSON or a summary) and returns the exit code: 0
/// certified, [`EXIT_UNCERTIFIED`] written but not certified.
pub fn certify(solid: Solid, args: &CertifyArgs) -> Result<ExitCode> {
    print_warnings(&solid.warnings);
    let label = solid.label.clone();
    certify_with(&label, args, |config| tp_ops::certify(solid, config))
}

/// As [`certify`], for a result that `run` extracts with the options of
/// `args` (several extractions in a row, as through a mesh).
pub fn certify_with(
    label: &str,
    args: &CertifyArgs,
    run: impl FnOnce(&Options) -> Result<tp_octree::Extraction, BooleanError>,
) -> Result<ExitCode> {
    let (config, bar, cancel) = options_of(args, "extracting")?;
    let label = label.to_string();
    let t0 = Instant::now();
    let out = run(&config);
    bar.finish();
    if let Err(BooleanError::Octree(OctreeError::Cancelled)) = out {
        return stopped(&config.exec, &label);
    }
    let out = out.context(label.clone())?;
    let seconds = t0.elapsed().as_secs_f64();
    if !write_unless_cancelled(&args.output, &out.mesh, &cancel)? {
        return stopped(&config.exec, &label);
    }
    let c = &out.certificate;
    let name = args.output.display().to_string();
    if args.json {
        print_json(&CertificateJson::new(c, seconds, &name))?;
    } else {
        print_certificate(c, seconds);
        if out.mesh.is_empty() {
            eprintln!(
                "tp: the result is empty: nothing of the solid is left ({name} has no triangles)"
            );
        }
        print!("{}", table(&name, &c.topology, 12));
    }
    Ok(if c.certified {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_UNCERTIFIED)
    })
}

/// The certificate's summary on stderr, with the time taken.
fn print_certificate(c: &Certificate, seconds: f64) {
    let text = c.to_string();
    let mut lines = text.lines();
    if let Some(first) = lines.next() {
        eprintln!("tp: {first}, {seconds:.3} s");
    }
    for line in lines {
        // The count of cells left unlisted points to the full list.
        match line
            .strip_prefix("  ... (")
            .and_then(|l| l.strip_suffix(" more)"))
        {
            Some(n) => eprintln!("tp:   ... ({n} more; see --json)"),
            None => eprintln!("tp: {line}"),
        }
    }
}

/// The warnings about the input on stderr.
pub fn print_warnings(warnings: &[tp_field::Warning]) {
    for w in warnings {
        eprintln!("tp: warning: {w}");
    }
}
