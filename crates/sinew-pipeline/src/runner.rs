//! The stage runner: one job through IK → ID → SO (and any registered
//! extension stages), and a whole study as one call, [`run_study`].
//!
//! ```no_run
//! use sinew_pipeline::{run_study, RunOptions, study::Study};
//! let study = Study::load(std::path::Path::new("studies/demo.toml"))?;
//! let r = run_study(&study, &RunOptions::default())?;
//! println!("{} job(s) failed; summary {}", r.failed().count(), r.summary_csv.display());
//! # Ok::<(), sinew_pipeline::PipelineError>(())
//! ```

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use sinew_id::payload::{LoadedGrfEstimate, Payload};
use sinew_ik::{IkOptions, IkProblem, MarkerTask};
use sinew_io::storage::StorageTable;

use crate::PipelineError;
use crate::batch::{BatchOptions, ChildCommand, JobOutcome, JobResult, Outcome, run_jobs};
use crate::extension::{JobContext, Registry};
use crate::manifest::StageRecord;
use crate::outputs::{group_force_table, ik_coordinates_table, ik_marker_errors_table, rms_by_column, write_so_outputs};
use crate::study::{Job, Stage, Study, shard_jobs};
use crate::summary::Summary;

/// How jobs are kept apart.
#[derive(Debug, Clone, Default)]
pub enum Isolation {
    /// On worker threads of this process (a job that aborts the process
    /// ends the run).
    #[default]
    InProcess,
    /// Each job in its own worker process, started with this command (a
    /// front end's `job-worker` subcommand that calls [`serve_job_worker`]).
    Worker(ChildCommand),
}

/// What happens during a run, for a progress display.
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum JobEvent<'a> {
    /// The output folder is locked and the jobs are about to start.
    RunStarted { study: &'a Study, jobs: &'a [Job], shard: Option<(usize, usize)>, threads: usize },
    /// A job started (from a worker thread).
    JobStarted { job: &'a Job },
    /// A job finished: `done` of `total` jobs are finished (from a worker
    /// thread).
    JobFinished { outcome: &'a JobOutcome, done: usize, total: usize },
    /// A subject's scale stage finished (done, skipped by resume, or
    /// failed), before the subject's trials start (from a worker thread).
    SubjectFinished { subject: &'a str, outcome: &'a crate::stages::scale::SubjectOutcome },
}

/// Receives the [`JobEvent`]s of a run; any `Fn(JobEvent) + Sync` is one.
pub trait Progress: Sync {
    fn event(&self, e: JobEvent<'_>);
}

impl<F: Fn(JobEvent<'_>) + Sync> Progress for F {
    fn event(&self, e: JobEvent<'_>) {
        self(e)
    }
}

/// Options of [`run_study`].
#[derive(Clone, Default)]
pub struct RunOptions<'a> {
    /// Worker threads (`None` = one per core).
    pub threads: Option<usize>,
    /// Skip jobs whose manifest is current (same inputs, settings, version).
    pub resume: bool,
    /// Run only shard K of N (1 ≤ K ≤ N).
    pub shard: Option<(usize, usize)>,
    pub isolation: Isolation,
    /// Stages and report sections of particular studies.
    pub registry: Registry,
    pub progress: Option<&'a dyn Progress>,
}

/// A finished run.
#[derive(Debug, Clone)]
pub struct StudyResult {
    /// One per job run, in the study's job order.
    pub outcomes: Vec<JobOutcome>,
    pub summary: Summary,
    /// `summary.csv` (`summary_shard_K_of_N.csv` for a shard); the Parquet
    /// copy is beside it.
    pub summary_csv: PathBuf,
    /// The study's `report.html`.
    pub report: PathBuf,
    /// `_shard_K_of_N` for a shard run, "" otherwise.
    pub tag: String,
    /// The scale stage of each subject the run's jobs use, in study order.
    pub subjects: Vec<(String, crate::stages::scale::SubjectOutcome)>,
}

impl StudyResult {
    /// The jobs that failed.
    pub fn failed(&self) -> impl Iterator<Item = &JobOutcome> {
        self.outcomes.iter().filter(|o| matches!(o.outcome, Outcome::Failed(_)))
    }
}

/// `_shard_K_of_N` for shard runs, "" otherwise: the suffix of every
/// study-level file a shard writes.
pub fn shard_tag(shard: Option<(usize, usize)>) -> String {
    shard.map(|(k, n)| format!("_shard_{k}_of_{n}")).unwrap_or_default()
}

/// Run every job of `study` (or of one shard) in parallel, each isolated as
/// `opts.isolation` says, then write the summary (CSV and Parquet), the
/// shard record and the HTML report. A job's failure is in its outcome,
/// not an error: the error is for the run itself (the output folder locked
/// or not writable, the report not written).
pub fn run_study(study: &Study, opts: &RunOptions<'_>) -> Result<StudyResult, PipelineError> {
    let jobs = match opts.shard {
        Some((k, n)) => shard_jobs(&study.jobs, k, n),
        None => study.jobs.clone(),
    };
    // One output folder, one run (held until this function returns).
    let _lock = crate::lock::lock_output(&study.output_root, opts.shard)?;
    let (threads, _) = crate::batch::worker_threads(opts.threads, jobs.len());
    if let Some(p) = opts.progress {
        p.event(JobEvent::RunStarted { study, jobs: &jobs, shard: opts.shard, threads });
    }
    let done = AtomicUsize::new(0);
    let total = jobs.len();
    let on_start = |job: &Job| {
        if let Some(p) = opts.progress {
            p.event(JobEvent::JobStarted { job });
        }
    };
    let on_done = |o: &JobOutcome| {
        let n = done.fetch_add(1, Ordering::SeqCst) + 1;
        if let Some(p) = opts.progress {
            p.event(JobEvent::JobFinished { outcome: o, done: n, total });
        }
    };
    let registry = &opts.registry;
    let runner = |job: &Job, out: &Path| run_job(job, out, registry).map_err(|e| e.chain_text());
    let isolate = match &opts.isolation {
        Isolation::InProcess => None,
        Isolation::Worker(c) => Some(c.clone()),
    };
    // The scale stage, once per subject, before the subjects' trials; the
    // trials of a subject that failed fail with its reason, unrun.
    let subjects = run_subjects(study, &jobs, opts.resume, threads, opts.progress)?;
    let failed_subject = |j: &Job| -> Option<String> {
        let s = j.subject.as_deref()?;
        match subjects.iter().find(|(n, _)| n == s).map(|(_, o)| o) {
            Some(crate::stages::scale::SubjectOutcome::Failed(e)) => Some(format!("the scale stage failed: {e}")),
            _ => None,
        }
    };
    let runnable: Vec<Job> = jobs.iter().filter(|j| failed_subject(j).is_none()).cloned().collect();
    let mut ran = run_jobs(
        &study.output_root,
        &runnable,
        &runner,
        &BatchOptions { threads: Some(threads), resume: opts.resume, isolate, on_start: Some(&on_start), on_done: Some(&on_done) },
    )?
    .into_iter();
    let mut outcomes = Vec::with_capacity(jobs.len());
    for j in &jobs {
        match failed_subject(j) {
            Some(e) => {
                // Nothing of the job is written; its old folder (if any) is
                // no longer the subject's result, so it goes.
                let dir = study.output_root.join(&j.name);
                let _ = std::fs::remove_dir_all(&dir);
                let o = JobOutcome { job: j.clone(), dir, outcome: Outcome::Failed(e) };
                on_done(&o);
                outcomes.push(o);
            }
            None => outcomes.extend(ran.next()),
        }
    }
    let summary = Summary::from_outcomes(&outcomes);
    let tag = shard_tag(opts.shard);
    let summary_csv = study.output_root.join(format!("summary{tag}.csv"));
    sinew_io::write_atomic(&summary_csv, summary.to_csv().as_bytes())?;
    #[cfg(feature = "parquet")]
    crate::summary_parquet::write_parquet(&summary, &summary_csv.with_extension("parquet"))?;
    if let Some((k, n)) = opts.shard {
        let study_file = std::fs::canonicalize(&study.file).unwrap_or_else(|_| study.file.clone());
        crate::summary::ShardInfo { study_file, shard: k, of: n, jobs: jobs.iter().map(|j| j.name.clone()).collect() }.write(&study.output_root)?;
    }
    // The report's per-job work on the run's threads.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .stack_size(crate::batch::WORKER_STACK_BYTES)
        .build()
        .map_err(|e| PipelineError::Output { file: study.output_root.clone(), msg: e.to_string() })?;
    let report = pool.install(|| crate::report::write_study_report(study, &outcomes, &summary, &tag, registry))?;
    Ok(StudyResult { outcomes, summary, summary_csv, report, tag, subjects })
}

/// The scale stage of every subject `jobs` use (in parallel, at most
/// `threads` at once), into `<output>/subjects/<subject>/`.
fn run_subjects(
    study: &Study,
    jobs: &[Job],
    resume: bool,
    threads: usize,
    progress: Option<&dyn Progress>,
) -> Result<Vec<(String, crate::stages::scale::SubjectOutcome)>, PipelineError> {
    use rayon::prelude::*;
    let used: Vec<&crate::study::SubjectJob> = study.subjects.iter().filter(|s| jobs.iter().any(|j| j.subject.as_deref() == Some(s.name.as_str()))).collect();
    if used.is_empty() {
        return Ok(Vec::new());
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.min(used.len()).max(1))
        .stack_size(crate::batch::WORKER_STACK_BYTES)
        .build()
        .map_err(|e| PipelineError::Output { file: study.output_root.clone(), msg: e.to_string() })?;
    Ok(pool.install(|| {
        used.par_iter()
            .map(|s| {
                let o = crate::stages::scale::run_subject(s, &study.output_root, resume);
                if let Some(p) = progress {
                    p.event(JobEvent::SubjectFinished { subject: &s.name, outcome: &o });
                }
                (s.name.clone(), o)
            })
            .collect()
    }))
}

/// The worker side of [`Isolation::Worker`]: read the job from standard
/// input, run it into `out_dir` with the extensions of `registry`, write
/// the reply. Returns the process exit code (0 when the job succeeded).
pub fn serve_job_worker(out_dir: &Path, registry: &Registry) -> i32 {
    let runner = |job: &Job, out: &Path| run_job(job, out, registry).map_err(|e| e.chain_text());
    crate::batch::serve_child_job(out_dir, &runner)
}

/// The job's actuators beyond the model's: its force-set file, then automatic
/// reserves on the coordinates no actuator drives, as SO and the analyses
/// on SO's forces both take them.
fn extra_actuators(job: &Job, model: &sinew_model::Model) -> Result<Vec<sinew_model::ForceElement>, PipelineError> {
    let mut extra = Vec::new();
    if let Some(p) = &job.model.actuators {
        extra = sinew_io::osim::load_force_set(p, model)?;
    }
    if let Some(f) = job.model.auto_reserves {
        let existing: Vec<sinew_model::ForceElement> = model.forces().iter().chain(&extra).cloned().collect();
        extra.extend(sinew_so::actuators::reserve_actuators(model, &existing, f)?);
    }
    Ok(extra)
}

fn payloads(job: &Job) -> Vec<Payload> {
    job.payloads
        .iter()
        .map(|p| Payload {
            body: p.body.clone(),
            mass_kg: p.mass_kg,
            com_m: nalgebra::Vector3::from(p.com_m),
            inertia_kgm2: nalgebra::Vector3::from(p.inertia_kg_m2.unwrap_or([0.0; 3])),
        })
        .collect()
}

fn time_range(job: &Job) -> [f64; 2] {
    job.time.unwrap_or([f64::NEG_INFINITY, f64::INFINITY])
}

fn finite(stage: &str, t: &StorageTable) -> Result<(), PipelineError> {
    crate::finite::check_table(stage, t).map_err(PipelineError::NonFinite)
}

/// One job's stages, writing into `out` (a private folder): IK (when the
/// job has markers and lists it), ID, SO, the analyses, then each registered extension
/// stage the job lists, then the job's plots.
pub fn run_job(job: &Job, out: &Path, registry: &Registry) -> Result<JobResult, PipelineError> {
    // Pre-flight errors (unreadable files, disjoint time ranges, mm/m
    // mix-ups, …) fail this job with the reason instead of wrong numbers.
    let errors: Vec<String> =
        crate::preflight::check_job(job).into_iter().filter(|f| f.severity == crate::check::Severity::Error).map(|f| f.to_string()).collect();
    if !errors.is_empty() {
        return Err(PipelineError::Preflight { errors });
    }
    for s in &job.stages {
        if !matches!(s, Stage::Ik | Stage::Id | Stage::So | Stage::Analyze) && registry.stage(*s).is_none() {
            return Err(PipelineError::UnknownStage(format!("{s:?}").to_lowercase()));
        }
    }
    let mut result = JobResult::default();
    // The subject's scale factors and static-pose marker error, from the
    // scale stage's manifest beside the scaled model.
    if job.subject.is_some()
        && let Some(m) = job.model.file.parent().and_then(crate::manifest::read_manifest)
    {
        result.summary.extend(m.summary.iter().map(|(k, v)| (k.clone(), *v)));
    }
    let allow_unsupported = job.model.allow_unsupported;
    let base = sinew_io::osim::load_with(&job.model.file, &sinew_io::osim::LoadOptions { allow_unsupported })?;
    result.unsupported_dropped.extend(base.dropped().iter().map(|d| format!("model: {d}")));
    let pl = payloads(job);
    let loaded_model = if pl.is_empty() { base.clone() } else { sinew_id::payload::apply_payloads(&base, &pl)? };
    let stem = &job.trial;
    // The files the stages read: the trial's own, or those converted from
    // its C3D file into the job's folder.
    let files = crate::trial_input::prepare(job, out)?;
    // ---- IK -------------------------------------------------------------
    let coords: StorageTable = if job.stages.contains(&Stage::Ik)
        && let Some(mp) = files.markers.as_ref()
    {
        let t = Instant::now();
        let mut markers = sinew_io::markers::read_any_with(mp, &sinew_io::trc::TrcOptions { allow_ragged: job.allow_ragged_trc })?;
        let mut rec = StageRecord { stage: "ik".into(), ..Default::default() };
        rec.warnings.extend(markers.warnings.iter().cloned());
        if job.fill_gaps_frames > 0 {
            for (m, n) in crate::gaps::fill_gaps(&mut markers, job.fill_gaps_frames) {
                rec.warnings.push(format!("filled {n} gap frame(s) of marker {m}"));
            }
        }
        // The marker and coordinate tasks of the task set, as `sinew ik
        // --setup` takes them (`from_file` targets from the job's
        // coordinates file); every model marker at weight 1 without one.
        let (tasks, coordinate_tasks) = match &job.model.ik_tasks {
            Some(p) => crate::tools::ik_tasks(&base, &sinew_io::ik_setup::read_task_set(p)?, job.coordinates.as_deref())?,
            None => (base.markers().iter().map(|m| MarkerTask { name: m.name.clone(), apply: true, weight: 1.0 }).collect(), Vec::new()),
        };
        let ik_opts = IkOptions { allow_unsupported, ..IkOptions::default() };
        let problem = IkProblem::new(&base, &markers.marker_names, &tasks, &coordinate_tasks, ik_opts)
            .map_err(|e| PipelineError::from(e).context(format!("setting up IK for {}", mp.display())))?;
        result.unsupported_dropped.extend(base.unsupported_constraints().iter().map(|u| format!("ik: {u}")));
        rec.warnings.extend(problem.warnings.iter().cloned());
        let [t0, t1] = time_range(job);
        let range = sinew_ik::frame_range(&markers.times_s, t0, t1).map_err(|e| PipelineError::from(e).context(mp.display().to_string()))?;
        let r = sinew_ik::solve_trial(&base, &problem, &markers.times_s, &markers.positions_m, range, false)?;
        let table = ik_coordinates_table(&base, &r);
        finite("IK", &table)?;
        sinew_io::storage::write(&out.join(format!("{stem}_ik.mot")), &table)?;
        sinew_io::storage::write(&out.join(format!("{stem}_ik_marker_errors.sto")), &ik_marker_errors_table(&r))?;
        let n = r.reports.len();
        rec.frames = n;
        rec.seconds = t.elapsed().as_secs_f64();
        let rms: Vec<f64> = r.reports.iter().map(|x| x.rms_error_m).collect();
        rec.stats.insert("mean_marker_rms_m".into(), rms.iter().sum::<f64>() / n.max(1) as f64);
        rec.stats.insert("max_marker_error_m".into(), r.reports.iter().map(|x| x.max_error_m).fold(0.0, f64::max));
        rec.stats.insert("flagged_frames".into(), r.flagged().count() as f64);
        rec.stats.insert("mean_iterations".into(), r.reports.iter().map(|x| x.iterations as f64).sum::<f64>() / n.max(1) as f64);
        result.summary.insert("ik_mean_marker_rms_mm".into(), 1e3 * rec.stats["mean_marker_rms_m"]);
        result.summary.insert("ik_max_marker_error_mm".into(), 1e3 * rec.stats["max_marker_error_m"]);
        result.stages.push(rec);
        table
    } else {
        let p = job.coordinates.as_ref().ok_or_else(|| PipelineError::MissingInput("no markers for IK and no coordinates file".into()))?;
        sinew_io::storage::read(p)?
    };
    // ---- external loads ---------------------------------------------------
    let loads = match &files.external_loads {
        None => None,
        Some(p) => {
            let spec = sinew_io::external_loads::read(p)?;
            let table = match &files.grf {
                Some(g) => sinew_io::storage::read(g)?,
                None => sinew_io::external_loads::read_data(&spec, p.parent().unwrap_or(Path::new(".")))?,
            };
            Some(sinew_id::external_loads::ExternalLoads::new(&loaded_model, &spec, &table)?)
        }
    };
    let prep =
        sinew_id::preprocess::PrepOptions { lowpass_hz: (job.lowpass_hz > 0.0).then_some(job.lowpass_hz), time_range_s: time_range(job), ..Default::default() };
    // ---- ID ---------------------------------------------------------------
    let estimate = job.estimate_loaded_grf && !pl.is_empty();
    let id_opts = || -> Result<sinew_id::tool::IdOptions, PipelineError> {
        let est = if estimate { Some(LoadedGrfEstimate::new(&loaded_model, &pl)?) } else { None };
        Ok(sinew_id::tool::IdOptions {
            prep: prep.clone(),
            forces_to_exclude: vec!["Muscles".into()],
            loaded_grf_estimate: est,
            allow_unsupported,
            ..Default::default()
        })
    };
    let mut id_result = None;
    if job.stages.contains(&Stage::Id) {
        let t = Instant::now();
        let opts = id_opts()?;
        let r = sinew_id::tool::run(&loaded_model, &coords, loads.as_ref(), &opts)?;
        if allow_unsupported {
            result.unsupported_dropped.extend(sinew_id::forces::plan(&loaded_model, &opts.forces_to_exclude).unsupported.iter().map(|u| format!("id: {u}")));
        }
        let tau = r.to_storage();
        finite("ID", &tau)?;
        sinew_io::storage::write(&out.join(format!("{stem}_id.sto")), &tau)?;
        let mut rec = StageRecord { stage: "id".into(), frames: r.times_s.len(), seconds: t.elapsed().as_secs_f64(), ..Default::default() };
        rec.warnings.extend(r.warnings.iter().cloned());
        rec.warnings.extend(r.notes.iter().cloned());
        for (j, l) in r.labels.iter().enumerate() {
            let peak = crate::finite::peak_abs(r.tau.iter().map(|row| row[j]));
            result.summary.insert(format!("id_peak_abs_{l}"), peak);
        }
        result.stages.push(rec);
        id_result = Some(r);
    }
    // The ground reactions SO took (the loaded ones with an estimate), for
    // the analyses on its forces.
    let mut loads_of_so = None;
    let mut so_forces = None;
    let mut so_paths = None;
    // ---- SO ---------------------------------------------------------------
    if job.stages.contains(&Stage::So) {
        let t = Instant::now();
        // With a loaded-GRF estimate SO takes the ground reactions ID
        // applied (measured plus the payloads' share), written beside the
        // results as `<trial>_loaded_grf.mot/.xml`.
        let mut so_loads = None;
        if estimate && let Some(l) = loads.as_ref() {
            let r = match id_result.take() {
                Some(r) => r,
                None => sinew_id::tool::run(&loaded_model, &coords, Some(l), &id_opts()?)?,
            };
            let datafile = format!("{stem}_loaded_grf.mot");
            if let Some((spec, table)) = crate::outputs::loaded_grf(&loaded_model, l, &r, &datafile) {
                finite("loaded ground reactions", &table)?;
                sinew_io::storage::write(&out.join(&datafile), &table)?;
                sinew_io::write_atomic(&out.join(format!("{stem}_loaded_grf.xml")), crate::outputs::external_loads_xml(&spec).as_bytes())?;
                so_loads = Some(sinew_id::external_loads::ExternalLoads::new(&loaded_model, &spec, &table)?);
            }
        }
        loads_of_so = so_loads.clone();
        let so_loads = so_loads.as_ref().or(loads.as_ref());
        let extra = extra_actuators(job, &loaded_model)?;
        if allow_unsupported {
            result.unsupported_dropped.extend(sinew_so::tool::unsupported_elements(&loaded_model, &loaded_model, &extra).iter().map(|u| format!("so: {u}")));
        }
        let opts = sinew_so::tool::SoToolOptions {
            prep: sinew_id::preprocess::PrepOptions { accelerations_from_speed_spline: true, ..prep.clone() },
            qp: sinew_so::SoOptions { exponent: job.so.activation_exponent, moment_matching_weight: job.so.moment_matching_weight, ..Default::default() },
            extra_forces: extra,
            include_passive_fiber_force: job.so.include_passive_force,
            volume_weighted: job.so.volume_weighted,
            allow_unsupported,
            keep_paths: registry.stages().any(|e| job.stages.contains(&e.stage()) && e.wants_so_paths()),
            ..Default::default()
        };
        let mut r = sinew_so::tool::run(&loaded_model, &coords, so_loads, &opts)?;
        so_paths = r.paths.take();
        finite("SO activations", &r.activation_table())?;
        let force_table = r.force_table();
        finite("SO forces", &force_table)?;
        write_so_outputs(&r, out, stem)?;
        so_forces = Some(force_table);
        let mut rec = StageRecord { stage: "so".into(), frames: r.times_s.len(), seconds: t.elapsed().as_secs_f64(), ..Default::default() };
        rec.warnings.extend(r.notes.iter().cloned());
        if estimate && loads.is_some() {
            rec.warnings.push(format!("SO uses the loaded ground reactions of ID (measured plus the payload's estimated share): {stem}_loaded_grf.mot"));
        }
        let troubled = r.troubled().count();
        rec.stats.insert("frames_with_unmet_demand".into(), troubled as f64);
        rec.stats.insert("mean_iterations".into(), r.frames.iter().map(|f| f.iterations as f64).sum::<f64>() / r.frames.len().max(1) as f64);
        result.summary.insert("so_frames_with_unmet_demand".into(), troubled as f64);
        // RMS force per muscle and per muscle group.
        let rms = rms_by_column(&r.names, &r.forces);
        for (name, v) in &rms {
            result.summary.insert(format!("so_rms_force_n_{name}"), *v);
        }
        for (g, members) in &job.muscle_groups {
            let vals: Vec<f64> = members.iter().filter_map(|m| rms.get(m).copied()).collect();
            if !vals.is_empty() {
                result.summary.insert(format!("so_group_rms_force_n_{g}"), (vals.iter().map(|v| v * v).sum::<f64>() / vals.len() as f64).sqrt());
            }
        }
        if let Some(t) = group_force_table(&r.names, &r.times_s, &r.forces, &job.muscle_groups) {
            sinew_io::storage::write(&out.join(format!("{stem}_group_forces.sto")), &t)?;
        }
        result.stages.push(rec);
    }
    // ---- analyses (joint reactions from the SO forces, …) -----------------
    if let (true, Some(a)) = (job.stages.contains(&Stage::Analyze), &job.analyze) {
        let t = Instant::now();
        // The files the earlier stages wrote, read back, so the stage equals
        // `sinew analyze` run on them.
        let ik_file = out.join(format!("{stem}_ik.mot"));
        let coordinates = if ik_file.exists() { sinew_io::storage::read(&ik_file)? } else { coords.clone() };
        let so_forces = if a.spec.needs_so_forces() { Some(sinew_io::storage::read(&out.join(format!("{stem}_StaticOptimization_force.sto")))?) } else { None };
        let extra = extra_actuators(job, &loaded_model)?;
        let stage_loads = loads_of_so.as_ref().or(loads.as_ref());
        let r = crate::stages::analyze::run(&loaded_model, &coordinates, stage_loads, extra, so_forces.as_ref(), &a.spec, stem, prep.clone())?;
        crate::stages::analyze::write_outputs(&r.result, out)?;
        let mut rec = StageRecord { stage: "analyze".into(), frames: r.result.frames, seconds: t.elapsed().as_secs_f64(), ..Default::default() };
        rec.warnings.extend(r.result.notes.iter().cloned());
        for (k, v) in crate::stages::analyze::summary_entries(&r.reaction_peaks) {
            result.summary.insert(k, v);
        }
        result.stages.push(rec);
    }
    // ---- extension stages -------------------------------------------------
    let so_loads = if so_forces.is_some() { loads_of_so.as_ref().or(loads.as_ref()) } else { None };
    let cx = JobContext {
        job,
        out_dir: out,
        model: &base,
        loaded_model: &loaded_model,
        coordinates: &coords,
        prep: &prep,
        so_forces: so_forces.as_ref(),
        so_loads,
        so_paths: so_paths.as_ref(),
    };
    for ext in registry.stages() {
        if job.stages.contains(&ext.stage()) {
            ext.run(&cx, &mut result)?;
        }
    }
    crate::report::write_job_plots(&base, out, stem)?;
    Ok(result)
}
