//! `sinew run STUDY.toml`: every job of a study through IK → ID → SO, in
//! parallel, each job isolated (see `sinew_pipeline::batch`), then the
//! study summary, plots and an HTML report.

use std::collections::BTreeMap;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use sinew_id::payload::{LoadedGrfEstimate, Payload};
use sinew_ik::{IkOptions, IkProblem, MarkerTask};
use sinew_io::storage::StorageTable;
use sinew_pipeline::batch::{run_jobs, BatchOptions, JobOutcome, JobResult, Outcome};
use sinew_pipeline::manifest::StageRecord;
use sinew_pipeline::study::{parse_shard, shard_jobs, Job, Stage, Study};
use sinew_pipeline::summary::Summary;

#[derive(Args)]
pub struct RunArgs {
    /// Study file (TOML).
    pub study: PathBuf,
    /// Skip jobs whose manifest is current (same inputs, settings, version).
    #[arg(long)]
    pub resume: bool,
    /// Run only shard K of N (e.g. a Slurm array task: --shard $((SLURM_ARRAY_TASK_ID+1))/$SLURM_ARRAY_TASK_COUNT).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Run even when the pre-flight check finds errors (the jobs concerned will fail).
    #[arg(long)]
    pub skip_check: bool,
    /// Run jobs on threads of this process instead of one worker process per
    /// job (saves ~25 ms a job; a job that aborts the process then ends the run).
    #[arg(long)]
    pub in_process: bool,
}

#[derive(Args)]
pub struct JobWorkerArgs {
    /// The job's private output folder.
    pub out_dir: PathBuf,
}

/// `sinew job-worker OUT_DIR`: the worker process of one job (see
/// `sinew_pipeline::batch::ChildCommand`).
pub fn job_worker(a: JobWorkerArgs) -> anyhow::Result<()> {
    let runner = |job: &Job, out: &Path| run_job(job, out).map_err(|e| format!("{e:#}"));
    match sinew_pipeline::batch::serve_child_job(&a.out_dir, &runner) {
        0 => Ok(()),
        code => Err(super::Failure { code: code as u8, message: "job failed".into(), printed: true }.into()),
    }
}

pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let study = Study::load(&a.study)?;
    let (jobs, shard) = match &a.shard {
        Some(s) => {
            let (k, n) = parse_shard(s).with_context(|| format!("--shard '{s}': expected K/N with 1 ≤ K ≤ N"))?;
            (shard_jobs(&study.jobs, k, n), Some((k, n)))
        }
        None => (study.jobs.clone(), None),
    };
    // One output folder, one run (held until this function returns).
    let _lock = sinew_pipeline::lock::lock_output(&study.output_root, shard)?;
    let (threads, note) = sinew_pipeline::batch::worker_threads(a.threads, jobs.len());
    if let Some(n) = note {
        eprintln!("note: {n}");
    }
    println!("study '{}': {} job(s){} → {}", study.spec.name, jobs.len(), shard.map(|(k, n)| format!(" (shard {k}/{n})")).unwrap_or_default(), study.output_root.display());
    if !a.skip_check {
        let errors = super::study::report_checks(&jobs);
        if errors > 0 {
            println!("pre-flight: {errors} error(s); the jobs concerned are expected to fail (their reasons are in the summary)");
        }
    }
    let done = AtomicUsize::new(0);
    let total = jobs.len();
    let t0 = Instant::now();
    let tty = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
    let bar = if tty {
        let b = indicatif::ProgressBar::new(total as u64);
        b.set_style(indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} jobs  {elapsed_precise} (ETA {eta})  {msg}").unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()));
        Some(b)
    } else {
        None
    };
    let report = |o: &JobOutcome| {
        let n = done.fetch_add(1, Ordering::SeqCst) + 1;
        let status = match &o.outcome {
            Outcome::Done(m) => format!("ok in {:.2} s", m.total_seconds),
            Outcome::Skipped(_) => "up to date (resumed)".into(),
            Outcome::Failed(e) => format!("FAILED: {e}"),
        };
        match &bar {
            Some(b) => {
                b.set_message(format!("{}: {status}", o.job.name));
                b.inc(1);
            }
            None => eprintln!("[{n}/{total}] {} {status} ({:.1} s elapsed)", o.job.name, t0.elapsed().as_secs_f64()),
        }
    };
    let runner = |job: &Job, out: &Path| run_job(job, out).map_err(|e| format!("{e:#}"));
    // Each job in its own process (this binary's `job-worker`), so that
    // nothing a job does can end the run.
    let isolate = if a.in_process { None } else { Some(sinew_pipeline::batch::ChildCommand { program: std::env::current_exe().context("locating the sinew binary for worker processes")?, args: vec!["job-worker".into()] }) };
    let outcomes = run_jobs(&study.output_root, &jobs, &runner, &BatchOptions { threads: Some(threads), resume: a.resume, isolate, on_done: Some(&report) })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let summary = Summary::from_outcomes(&outcomes);
    let tag = shard_tag(shard);
    let summary_path = study.output_root.join(format!("summary{tag}.csv"));
    sinew_io::write_atomic(&summary_path, summary.to_csv().as_bytes())?;
    sinew_pipeline::summary_parquet::write_parquet(&summary, &summary_path.with_extension("parquet"))?;
    if let Some((k, n)) = shard {
        let study_file = std::fs::canonicalize(&study.file).unwrap_or_else(|_| study.file.clone());
        sinew_pipeline::summary::ShardInfo { study_file, shard: k, of: n, jobs: jobs.iter().map(|j| j.name.clone()).collect() }.write(&study.output_root)?;
    }
    let failed: Vec<&JobOutcome> = outcomes.iter().filter(|o| matches!(o.outcome, Outcome::Failed(_))).collect();
    let report_path = crate::commands::report::write_study_report(&study, &outcomes, &summary, &tag)?;
    for f in &failed {
        if let Outcome::Failed(e) = &f.outcome {
            println!("  FAILED {}: {e}", f.job.name);
        }
    }
    let line = format!(
        "{} job(s) ok, {} failed in {:.2} s; summary {}; report {}",
        outcomes.len() - failed.len(),
        failed.len(),
        t0.elapsed().as_secs_f64(),
        summary_path.display(),
        report_path.display()
    );
    if failed.is_empty() {
        println!("{line}");
        Ok(())
    } else {
        println!("{line}; exit code {}: {} of {} job(s) FAILED", super::exit::JOBS_FAILED, failed.len(), outcomes.len());
        Err(super::Failure { code: super::exit::JOBS_FAILED, message: format!("{} of {} job(s) failed", failed.len(), outcomes.len()), printed: true }.into())
    }
}

/// `_shard_K_of_N` for shard runs, "" otherwise: the suffix of every
/// study-level file a shard writes.
pub fn shard_tag(shard: Option<(usize, usize)>) -> String {
    shard.map(|(k, n)| format!("_shard_{k}_of_{n}")).unwrap_or_default()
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

/// One job's stages, writing into `out` (a private folder).
pub fn run_job(job: &Job, out: &Path) -> anyhow::Result<JobResult> {
    // Pre-flight errors (unreadable files, disjoint time ranges, mm/m
    // mix-ups, …) fail this job with the reason instead of wrong numbers.
    let errors: Vec<String> = sinew_pipeline::preflight::check_job(job)
        .into_iter()
        .filter(|f| f.severity == sinew_pipeline::check::Severity::Error)
        .map(|f| f.to_string())
        .collect();
    if !errors.is_empty() {
        anyhow::bail!("pre-flight check failed: {}", errors.join("; "));
    }
    let mut result = JobResult::default();
    let allow_unsupported = job.model.allow_unsupported;
    let base = sinew_io::osim::load_with(&job.model.file, &sinew_io::osim::LoadOptions { allow_unsupported })?;
    result.unsupported_dropped.extend(base.dropped.iter().map(|d| format!("model: {d}")));
    let pl = payloads(job);
    let loaded_model = if pl.is_empty() { base.clone() } else { sinew_id::payload::apply_payloads(&base, &pl)? };
    let stem = &job.trial;
    // ---- IK -------------------------------------------------------------
    let coords: StorageTable = if job.stages.contains(&Stage::Ik) && job.markers.is_some() {
        let t = Instant::now();
        let mp = job.markers.as_ref().expect("checked");
        let mut markers = sinew_io::markers::read_any_with(mp, &sinew_io::trc::TrcOptions { allow_ragged: job.allow_ragged_trc })?;
        let mut rec = StageRecord { stage: "ik".into(), ..Default::default() };
        rec.warnings.extend(markers.warnings.iter().cloned());
        if job.fill_gaps_frames > 0 {
            for (m, n) in sinew_pipeline::gaps::fill_gaps(&mut markers, job.fill_gaps_frames) {
                rec.warnings.push(format!("filled {n} gap frame(s) of marker {m}"));
            }
        }
        let tasks: Vec<MarkerTask> = match &job.model.ik_tasks {
            Some(p) => sinew_io::ik_setup::read_task_set(p)?.marker_tasks.iter().map(|t| MarkerTask { name: t.name.clone(), apply: t.apply, weight: t.weight }).collect(),
            None => base.markers.iter().map(|m| MarkerTask { name: m.name.clone(), apply: true, weight: 1.0 }).collect(),
        };
        let ik_opts = IkOptions { allow_unsupported, ..IkOptions::default() };
        let problem = IkProblem::new(&base, &markers.marker_names, &tasks, &[], ik_opts).with_context(|| format!("setting up IK for {}", mp.display()))?;
        result.unsupported_dropped.extend(base.unsupported_constraints.iter().map(|u| format!("ik: {u}")));
        rec.warnings.extend(problem.warnings.iter().cloned());
        let [t0, t1] = time_range(job);
        let range = sinew_ik::frame_range(&markers.times_s, t0, t1).with_context(|| mp.display().to_string())?;
        let r = sinew_ik::solve_trial(&base, &problem, &markers.times_s, &markers.positions_m, range, false)?;
        let table = super::ik::coordinates_table(&base, &r);
        sinew_pipeline::finite::check_table("IK", &table).map_err(anyhow::Error::msg)?;
        sinew_io::storage::write(&out.join(format!("{stem}_ik.mot")), &table)?;
        sinew_io::storage::write(&out.join(format!("{stem}_ik_marker_errors.sto")), &super::ik::errors_table(&r))?;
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
        let p = job.coordinates.as_ref().context("no markers for IK and no coordinates file")?;
        sinew_io::storage::read(p)?
    };
    // ---- external loads ---------------------------------------------------
    let loads = match &job.external_loads {
        None => None,
        Some(p) => {
            let spec = sinew_io::external_loads::read(p)?;
            let table = match &job.grf {
                Some(g) => sinew_io::storage::read(g)?,
                None => spec.read_data(p.parent().unwrap_or(Path::new(".")))?,
            };
            Some(sinew_id::external_loads::ExternalLoads::new(&loaded_model, &spec, &table)?)
        }
    };
    let prep = sinew_id::preprocess::PrepOptions { lowpass_hz: (job.lowpass_hz > 0.0).then_some(job.lowpass_hz), time_range_s: time_range(job), ..Default::default() };
    // ---- ID ---------------------------------------------------------------
    if job.stages.contains(&Stage::Id) {
        let t = Instant::now();
        let est = if job.estimate_loaded_grf && !pl.is_empty() { Some(LoadedGrfEstimate::new(&loaded_model, &pl)?) } else { None };
        let opts = sinew_id::tool::IdOptions { prep: prep.clone(), forces_to_exclude: vec!["Muscles".into()], loaded_grf_estimate: est, allow_unsupported, ..Default::default() };
        let r = sinew_id::tool::run(&loaded_model, &coords, loads.as_ref(), &opts)?;
        if allow_unsupported {
            result.unsupported_dropped.extend(sinew_id::forces::plan(&loaded_model, &opts.forces_to_exclude).unsupported.iter().map(|u| format!("id: {u}")));
        }
        let tau = r.to_storage();
        sinew_pipeline::finite::check_table("ID", &tau).map_err(anyhow::Error::msg)?;
        sinew_io::storage::write(&out.join(format!("{stem}_id.sto")), &tau)?;
        let mut rec = StageRecord { stage: "id".into(), frames: r.times_s.len(), seconds: t.elapsed().as_secs_f64(), ..Default::default() };
        rec.warnings.extend(r.warnings.iter().cloned());
        rec.warnings.extend(r.notes.iter().cloned());
        for (j, l) in r.labels.iter().enumerate() {
            let peak = sinew_pipeline::finite::peak_abs(r.tau.iter().map(|row| row[j]));
            result.summary.insert(format!("id_peak_abs_{l}"), peak);
        }
        result.stages.push(rec);
    }
    // ---- SO ---------------------------------------------------------------
    if job.stages.contains(&Stage::So) {
        let t = Instant::now();
        let mut extra = Vec::new();
        if let Some(a) = &job.model.actuators {
            extra = sinew_io::osim::load_force_set(a, &loaded_model)?;
        }
        if let Some(f) = job.model.auto_reserves {
            let existing: Vec<sinew_model::ForceElement> = loaded_model.forces.iter().chain(&extra).cloned().collect();
            extra.extend(sinew_so::actuators::reserve_actuators(&loaded_model, &existing, f)?);
        }
        if allow_unsupported {
            result.unsupported_dropped.extend(sinew_so::tool::unsupported_elements(&loaded_model, &loaded_model, &extra).iter().map(|u| format!("so: {u}")));
        }
        let opts = sinew_so::tool::SoToolOptions {
            prep: sinew_id::preprocess::PrepOptions { accelerations_from_speed_spline: true, ..prep.clone() },
            extra_forces: extra,
            allow_unsupported,
            ..Default::default()
        };
        let r = sinew_so::tool::run(&loaded_model, &coords, loads.as_ref(), &opts)?;
        sinew_pipeline::finite::check_table("SO activations", &r.activation_table()).map_err(anyhow::Error::msg)?;
        sinew_pipeline::finite::check_table("SO forces", &r.force_table()).map_err(anyhow::Error::msg)?;
        super::so::write_outputs(&r, out, stem)?;
        let mut rec = StageRecord { stage: "so".into(), frames: r.times_s.len(), seconds: t.elapsed().as_secs_f64(), ..Default::default() };
        rec.warnings.extend(r.notes.iter().cloned());
        if job.estimate_loaded_grf && !pl.is_empty() {
            rec.warnings.push("SO uses the measured (unloaded) ground reactions: the payload's weight is carried by the pelvis residual actuators, not the legs".into());
        }
        let troubled = r.troubled().count();
        rec.stats.insert("frames_with_unmet_demand".into(), troubled as f64);
        rec.stats.insert("mean_iterations".into(), r.frames.iter().map(|f| f.iterations as f64).sum::<f64>() / r.frames.len().max(1) as f64);
        result.summary.insert("so_frames_with_unmet_demand".into(), troubled as f64);
        // RMS force per muscle and per group (seed paper 001, Table 8).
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
        let mut extra = Vec::new();
        if let Some(p) = &job.model.actuators {
            extra = sinew_io::osim::load_force_set(p, &loaded_model)?;
        }
        if let Some(f) = job.model.auto_reserves {
            let existing: Vec<sinew_model::ForceElement> = loaded_model.forces.iter().chain(&extra).cloned().collect();
            extra.extend(sinew_so::actuators::reserve_actuators(&loaded_model, &existing, f)?);
        }
        let r = sinew_pipeline::stages::analyze::run(&loaded_model, &coordinates, loads.as_ref(), extra, so_forces.as_ref(), &a.spec, stem, prep.clone())?;
        super::analyze::write_outputs(&r.result, out)?;
        let mut rec = StageRecord { stage: "analyze".into(), frames: r.result.frames, seconds: t.elapsed().as_secs_f64(), ..Default::default() };
        rec.warnings.extend(r.result.notes.iter().cloned());
        for (k, v) in sinew_pipeline::stages::analyze::summary_entries(&r.reaction_peaks) {
            result.summary.insert(k, v);
        }
        result.stages.push(rec);
    }
    // ---- mechanisms (seed paper 001) --------------------------------------
    if job.stages.contains(&Stage::Mechanism) {
        let t = Instant::now();
        let opts = mechanism_options(&job.mechanism, prep.clone())?;
        let c = sinew_rehab::compare(&base, &coords, &opts).context("mechanism comparison")?;
        let series = [("human", &c.human_nm), ("exoskeleton", &c.exoskeleton_nm), ("end-effector", &c.end_effector_nm)];
        for (what, rows) in series {
            if let Some((i, _)) = rows.iter().enumerate().find(|(_, r)| r.iter().any(|v| !v.is_finite())) {
                anyhow::bail!("mechanism: non-finite {what} torque at t = {} s", c.times_s.get(i).copied().unwrap_or(f64::NAN));
            }
        }
        if let Some(i) = c.hand_force_n.iter().position(|f| !f.iter().all(|v| v.is_finite())) {
            anyhow::bail!("mechanism: non-finite hand force at t = {} s", c.times_s.get(i).copied().unwrap_or(f64::NAN));
        }
        super::mechanism::write_outputs(&c, out, stem)?;
        let mut rec = StageRecord { stage: "mechanism".into(), frames: c.times_s.len(), seconds: t.elapsed().as_secs_f64(), ..Default::default() };
        rec.warnings.extend(c.notes.iter().cloned());
        for p in c.peaks() {
            result.summary.insert(format!("mech_exo_peak_abs_nm_{}", p.coordinate), p.exoskeleton_nm);
            result.summary.insert(format!("mech_ee_peak_abs_nm_{}", p.coordinate), p.end_effector_nm);
        }
        let (over_x, over_e) = c.over_threshold();
        result.summary.insert("mech_exo_joints_over_threshold".into(), over_x.len() as f64);
        result.summary.insert("mech_ee_joints_over_threshold".into(), over_e.len() as f64);
        result.summary.insert("mech_exo_frechet_mm".into(), 1e3 * c.exoskeleton_fit.frechet_m);
        result.summary.insert("mech_ee_frechet_mm".into(), 1e3 * c.end_effector_fit.frechet_m);
        if let (Some(a), Some(b)) = (&c.exoskeleton_fit.r2, &c.end_effector_fit.r2) {
            result.summary.insert("mech_exo_r2_pooled".into(), a.pooled);
            result.summary.insert("mech_ee_r2_pooled".into(), b.pooled);
        }
        result.summary.insert("mech_gh_excursion_mm".into(), 1e3 * c.gh_excursion_m());
        result.summary.insert("mech_ee_max_hand_force_n".into(), c.max_hand_force_n());
        rec.stats.insert("exo_frechet_m".into(), c.exoskeleton_fit.frechet_m);
        rec.stats.insert("ee_frechet_m".into(), c.end_effector_fit.frechet_m);
        result.stages.push(rec);
    }
    crate::commands::report::write_job_plots(&base, out, stem)?;
    Ok(result)
}

/// The study's `[mechanism]` settings as `sinew_rehab` options.
pub fn mechanism_options(m: &sinew_pipeline::study::MechanismSpec, prep: sinew_id::preprocess::PrepOptions) -> anyhow::Result<sinew_rehab::MechanismOptions> {
    Ok(sinew_rehab::MechanismOptions {
        hand_body: m.hand_body.clone(),
        hand_point_m: m.hand_point_m.map(nalgebra::Vector3::from),
        upper_arm_body: m.upper_arm_body.clone(),
        forearm_body: m.forearm_body.clone(),
        link_area_m2: m.link_area_m2,
        threshold_nm: m.threshold_nm,
        prep,
        exo_shoulder: super::mechanism::parse_shoulder(&m.exo_shoulder)?,
        exo_shoulder_offset_m: nalgebra::Vector3::from(m.exo_shoulder_offset_m),
        cuff_stiffness_n_per_m: m.cuff_stiffness_n_per_m,
        end_effector_planar: m.end_effector != "spatial",
        hand_force_damping_m: m.hand_force_damping_m,
        ..Default::default()
    })
}

/// Per frame and muscle group: the RMS over the group's muscles of their
/// forces (`<group>_rms_n`, the quantity of seed paper 001's Table 8 rows)
/// and their sum (`<group>_sum_n`), N. `None` without groups that name a
/// muscle of the result.
pub fn group_force_table(names: &[String], times_s: &[f64], forces: &[Vec<f64>], groups: &BTreeMap<String, Vec<String>>) -> Option<StorageTable> {
    let mut labels = Vec::new();
    let mut cols: Vec<Vec<usize>> = Vec::new();
    for (g, members) in groups {
        let idx: Vec<usize> = members.iter().filter_map(|m| names.iter().position(|n| n == m)).collect();
        if !idx.is_empty() {
            let g = g.replace(' ', "_");
            labels.push(format!("{g}_rms_n"));
            labels.push(format!("{g}_sum_n"));
            cols.push(idx);
        }
    }
    if cols.is_empty() {
        return None;
    }
    let data = forces
        .iter()
        .map(|row| {
            cols.iter()
                .flat_map(|idx| {
                    let ss: f64 = idx.iter().map(|&i| row[i] * row[i]).sum();
                    [(ss / idx.len() as f64).sqrt(), idx.iter().map(|&i| row[i]).sum()]
                })
                .collect()
        })
        .collect();
    Some(StorageTable::new("muscle group forces", false, labels, times_s.to_vec(), data))
}

/// RMS over time of each column.
pub fn rms_by_column(names: &[String], rows: &[Vec<f64>]) -> BTreeMap<String, f64> {
    let n = rows.len().max(1) as f64;
    names.iter().enumerate().map(|(j, name)| (name.clone(), (rows.iter().map(|r| r[j] * r[j]).sum::<f64>() / n).sqrt())).collect()
}

#[derive(Args)]
pub struct DemoArgs {
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// The bundled demo study (`studies/demo.toml`, run from the repository).
pub fn demo(a: DemoArgs) -> anyhow::Result<()> {
    let study = PathBuf::from("studies/demo.toml");
    if !study.exists() {
        anyhow::bail!("studies/demo.toml not found: run `sinew demo` from the root of the Sinew repository");
    }
    run(RunArgs { study, resume: false, shard: None, threads: a.threads, skip_check: false, in_process: false })
}
