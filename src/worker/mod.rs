//! The worker pool: claims queued campaigns from the [`Store`], holds their leases with
//! heartbeats, runs them through a [`CampaignRunner`] on a dedicated rayon pool (never on the
//! async runtime; panics caught and recorded as failures), commits every step in one
//! transaction, and returns campaigns whose worker died (expired lease) to the queue.
//!
//! Data flow of one campaign: the runner, on a rayon thread, hands each [`StepOutput`] to a
//! bounded channel (capacity 1: the physics never runs more than one step ahead of the
//! database); an async task serialises it, commits it ([`Store::commit_step`]) and then
//! broadcasts a [`CampaignEvent`] for SSE subscribers. A resumed campaign gets its last
//! committed checkpoint back, so it ends bit-identical to an uninterrupted run when the runner
//! is deterministic.
//!
//! Claims are fenced per claim: each gets a fresh owner name (process, slot, claim number) and
//! the attempt number, and every heartbeat, commit, finish and release names both
//! ([`crate::store::Lease`]). A slot claims only campaigns of its own runner.
//!
//! Cancellation: the API sets the flag in the database (and, on PostgreSQL, NOTIFYs); the
//! worker sees it at once in its own process, through the notification, or at the latest at the
//! next heartbeat, and ends the campaign `cancelled` at once, even in the middle of a step (the
//! step being computed is dropped).
//!
//! Shutdown ([`Worker::shutdown`]): stop claiming, let each running campaign finish its current
//! step within `stop_grace`, commit it, and give the campaign back to the queue (`queued`, lease
//! cleared, the attempt not counted as lost); past `stop_grace` it is given back at its last
//! committed step.

pub mod calibration;
pub mod demo;
pub mod physics;
pub mod runner;

use std::collections::HashMap;
use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::Serialize;
use tokio::sync::{Notify, broadcast, mpsc, watch};
use tokio::task::JoinHandle;

pub use runner::{CampaignRunner, Checkpoint, Control, RunEnd, RunError, StepOutput, ValidSpec};

use crate::store::{Claimed, Lease, MAX_STEPS_END, Status, StepRecord, Store};

/// Worker settings.
#[derive(Debug, Clone)]
pub struct WorkerConfig {
    /// Number of campaigns run at once (worker slots), ≥ 1. Each slot has its own rayon pool
    /// of ⌈CPUs / workers⌉ threads.
    pub workers: usize,
    /// Lease length; heartbeats every third of it. A campaign whose worker stops
    /// heartbeating is returned to the queue once the lease has expired.
    pub lease: Duration,
    /// How often an idle worker looks for queued campaigns (submissions also wake it at once).
    pub poll: Duration,
    /// A campaign whose worker died (lease expired) this many times is failed instead of
    /// re-queued; graceful stops do not count.
    pub max_attempts: i64,
    /// Minimum interval between progress (ETA) writes of one campaign.
    pub progress_interval: Duration,
    /// On shutdown, how long a running step may take to finish before the campaign is given
    /// back at its last committed step.
    pub stop_grace: Duration,
    /// Whether this process claims and runs campaigns (`--role all|worker`).
    pub claims: bool,
    /// Most bytes one campaign's steps may take in the store (metrics, wear distributions and
    /// profile texts, as [`stored_bytes`] counts them); the step that would pass it is not
    /// committed and the campaign fails, its earlier steps kept. Default
    /// [`crate::campaign::admission::MAX_CAMPAIGN_BYTES`].
    pub max_campaign_bytes: u64,
}

impl Default for WorkerConfig {
    fn default() -> Self {
        Self {
            workers: 1,
            lease: Duration::from_secs(30),
            poll: Duration::from_millis(500),
            max_attempts: 3,
            progress_interval: Duration::from_secs(1),
            stop_grace: Duration::from_secs(10),
            claims: true,
            max_campaign_bytes: crate::campaign::admission::MAX_CAMPAIGN_BYTES,
        }
    }
}

/// A progress or end notice for SSE subscribers.
#[derive(Debug, Clone, Serialize)]
pub struct CampaignEvent {
    /// Campaign id.
    pub id: i64,
    /// Status after this event.
    pub status: Status,
    /// Step just committed (progress events).
    pub step: Option<u32>,
    /// Distance covered, m.
    pub distance_m: f64,
    /// Fraction done, 0..1.
    pub progress: f64,
    /// Failure message (end events of failed campaigns).
    pub error: Option<String>,
    /// Why it ended (end events): `distance`, `limit`, `max_steps`, `cancelled` or `failed`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_reason: Option<&'static str>,
    /// The maintenance limit that ended it (end events with `end_reason` `limit`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub limit: Option<serde_json::Value>,
}

/// Upper bounds (s) of the step-time histogram buckets exported by `GET /metrics`.
pub const STEP_BUCKETS_S: [f64; 9] = [0.01, 0.05, 0.1, 0.25, 0.5, 1.0, 5.0, 30.0, 120.0];

/// Step-time statistics since start-up (for `GET /metrics`).
#[derive(Debug, Default)]
pub struct StepStats {
    /// Steps committed.
    pub count: AtomicU64,
    /// Sum of step computing times, µs.
    pub sum_us: AtomicU64,
    /// Cumulative bucket counts for [`STEP_BUCKETS_S`].
    pub buckets: [AtomicU64; 9],
    /// Campaigns ended by this process (any terminal status).
    pub finished: AtomicU64,
}

impl StepStats {
    fn record(&self, secs: f64) {
        self.count.fetch_add(1, Ordering::Relaxed);
        self.sum_us.fetch_add((secs * 1e6) as u64, Ordering::Relaxed);
        for (b, le) in self.buckets.iter().zip(STEP_BUCKETS_S) {
            if secs <= le {
                b.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

/// A running campaign's cancel flag (read by the runner between steps) and a wake-up for its
/// worker task (which then ends the campaign at once).
#[derive(Debug, Default)]
pub struct CancelSignal {
    /// Set once a cancel was requested.
    pub flag: AtomicBool,
    /// Notified when the flag is set.
    pub notify: Notify,
}

/// What the HTTP handlers and the workers share.
pub struct Shared {
    /// The database.
    pub store: Store,
    /// The campaign implementation.
    pub runner: Arc<dyn CampaignRunner>,
    /// Ids of campaigns that changed (a step, an end, a cancel), from this process's workers
    /// and, on PostgreSQL, from NOTIFY: a wake-up for SSE streams, which read the database.
    pub events: broadcast::Sender<i64>,
    /// Cancel signals of the campaigns running in this process.
    pub cancels: Mutex<HashMap<i64, Arc<CancelSignal>>>,
    /// Wakes idle workers (a campaign was submitted or recovered).
    pub wake: Notify,
    /// Step-time statistics.
    pub stats: StepStats,
    /// Name of this process (`<host>-pid<pid>-<start time>`); each claim's lease owner is this
    /// name, the slot and a claim number.
    pub owner: String,
    /// Claims made by this process (numbers each claim's lease owner).
    pub claim_seq: AtomicU64,
    /// Settings.
    pub config: WorkerConfig,
    /// Recently rendered profile downloads (committed steps never change).
    pub downloads: DownloadCache,
    /// Recently read profiles of committed steps, by (campaign, step): committed steps never
    /// change, so a hit needs only the campaign to still exist.
    pub step_profiles: StepProfilesCache,
}

/// A small cache of rendered profile downloads (CSV / SIMPACK text) keyed by
/// (campaign, step, profile name, format). Committed steps are immutable and campaign ids are
/// never reused (AUTOINCREMENT), so entries never go stale; the oldest entry is evicted past
/// [`DownloadCache::CAPACITY`].
#[derive(Debug, Default)]
pub struct DownloadCache {
    entries: Mutex<std::collections::VecDeque<(DownloadKey, Arc<Download>)>>,
}

/// A rendered profile file.
#[derive(Debug)]
pub struct Download {
    /// File contents.
    pub text: String,
    /// File extension (`csv`, `prw` for a wheel, `prr` for a rail).
    pub ext: &'static str,
}

/// (campaign id, step, profile name, format) of a download.
pub type DownloadKey = (i64, i64, String, &'static str);

impl DownloadCache {
    /// Number of entries kept.
    pub const CAPACITY: usize = 64;

    /// The cached text for `key`, if any.
    pub fn get(&self, key: &DownloadKey) -> Option<Arc<Download>> {
        let e = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        e.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
    }

    /// Remember `text` for `key`.
    pub fn put(&self, key: DownloadKey, text: Arc<Download>) {
        let mut e = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        if e.iter().any(|(k, _)| *k == key) {
            return;
        }
        if e.len() >= Self::CAPACITY {
            e.pop_front();
        }
        e.push_back((key, text));
    }
}

/// (campaign, step) and its profiles.
type StepProfilesEntry = ((i64, i64), Arc<crate::store::StepProfiles>);

/// A small cache of committed steps' profiles (see [`Shared::step_profiles`]).
#[derive(Debug, Default)]
pub struct StepProfilesCache {
    entries: Mutex<std::collections::VecDeque<StepProfilesEntry>>,
}

impl StepProfilesCache {
    /// Number of entries kept.
    pub const CAPACITY: usize = 16;

    /// The cached profiles of (campaign, step).
    pub fn get(&self, key: (i64, i64)) -> Option<Arc<crate::store::StepProfiles>> {
        let e = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        e.iter().find(|(k, _)| *k == key).map(|(_, v)| v.clone())
    }

    /// Remember the profiles of (campaign, step).
    pub fn put(&self, key: (i64, i64), v: Arc<crate::store::StepProfiles>) {
        let mut e = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        if e.iter().any(|(k, _)| *k == key) {
            return;
        }
        if e.len() >= Self::CAPACITY {
            e.pop_front();
        }
        e.push_back((key, v));
    }
}

impl Shared {
    /// Shared state over `store` and `runner`.
    pub fn new(store: Store, runner: Arc<dyn CampaignRunner>, config: WorkerConfig) -> Arc<Self> {
        let host = std::fs::read_to_string("/etc/hostname")
            .ok()
            .map(|h| h.trim().to_string())
            .filter(|h| !h.is_empty())
            .unwrap_or_else(|| "host".into());
        let owner = format!(
            "{host}-pid{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_nanos())
                .unwrap_or(0)
        );
        Arc::new(Self {
            store,
            runner,
            events: broadcast::channel(1024).0,
            cancels: Mutex::new(HashMap::new()),
            wake: Notify::new(),
            stats: StepStats::default(),
            owner,
            claim_seq: AtomicU64::new(0),
            config,
            downloads: DownloadCache::default(),
            step_profiles: StepProfilesCache::default(),
        })
    }

    /// Set the in-process cancel flag of a running campaign (the database flag is set by the
    /// store; heartbeats pick it up in any process).
    pub fn signal_cancel(&self, id: i64) {
        if let Some(f) = self.cancels.lock().unwrap_or_else(|e| e.into_inner()).get(&id) {
            f.flag.store(true, Ordering::SeqCst);
            f.notify.notify_one();
        }
    }

    /// Tell this process's SSE streams that campaign `id` changed.
    pub fn changed(&self, id: i64) {
        let _ = self.events.send(id);
    }
}

/// On PostgreSQL, LISTEN for submissions (wake idle slots), campaign changes (wake SSE streams)
/// and cancel requests (signal the running campaign) until `stop`; polling stays the fallback, so
/// a lost connection or a missed notification only delays. Nothing to do on SQLite, nor behind a
/// transaction-mode pooler (polling only).
pub fn start_listener(shared: Arc<Shared>, mut stop: watch::Receiver<bool>) -> Option<JoinHandle<()>> {
    use crate::store::postgres::{CANCEL_CHANNEL, EVENTS_CHANNEL, QUEUE_CHANNEL};
    let pg = shared.store.postgres()?.clone();
    Some(tokio::spawn(async move {
        loop {
            let mut listener = match pg.listener().await {
                Ok(Some(l)) => l,
                Ok(None) => {
                    tracing::info!(
                        "database behind a transaction-mode pooler: LISTEN is off, polling every {:?}",
                        shared.config.poll
                    );
                    return;
                }
                Err(e) => {
                    tracing::warn!("LISTEN failed ({e}); polling only, retrying in 5 s");
                    tokio::select! {
                        _ = tokio::time::sleep(Duration::from_secs(5)) => continue,
                        _ = stopped(&mut stop) => return,
                    }
                }
            };
            loop {
                tokio::select! {
                    n = listener.recv() => match n {
                        Ok(n) => {
                            let id = n.payload().parse::<i64>().ok();
                            match n.channel() {
                                QUEUE_CHANNEL => shared.wake.notify_waiters(),
                                EVENTS_CHANNEL => if let Some(id) = id { shared.changed(id) },
                                CANCEL_CHANNEL => if let Some(id) = id { shared.signal_cancel(id) },
                                _ => {}
                            }
                        }
                        Err(e) => {
                            tracing::warn!("LISTEN connection: {e}; reconnecting");
                            tokio::time::sleep(Duration::from_millis(500)).await;
                            break;
                        }
                    },
                    _ = stopped(&mut stop) => return,
                }
            }
        }
    }))
}

/// The running worker pool.
pub struct Worker {
    tasks: Vec<JoinHandle<()>>,
}

enum Msg {
    Step(Box<StepOutput>, f64),
    End(Result<Result<RunEnd, RunError>, String>),
}

impl Worker {
    /// Start `config.workers` worker slots and the lease-recovery task on the current tokio
    /// runtime. They stop claiming when `stop` becomes true.
    pub fn start(shared: Arc<Shared>, stop: watch::Receiver<bool>) -> std::io::Result<Worker> {
        let n = shared.config.workers.max(1);
        // Each slot runs its campaign on a pool of its own, ⌈CPUs / slots⌉ threads: a slot that
        // waits in `join` or `in_place_scope` can steal only its own campaign's tasks, so a short
        // campaign's time does not depend on what the other slots run. The outputs do not
        // depend on the pool's size (`the_outputs_do_not_depend_on_the_threads` in
        // src/campaign/run.rs; tests/service_fair_slots.rs on the service).
        let cpus = std::thread::available_parallelism().map_or(1, |c| c.get());
        let per_slot = cpus.div_ceil(n);
        tracing::info!("{n} worker slots, each with a rayon pool of {per_slot} thread(s) ({cpus} CPUs)");
        let mut tasks = Vec::new();
        tasks.push(tokio::spawn(recovery_loop(shared.clone(), stop.clone())));
        for slot in 0..n {
            let pool = Arc::new(
                rayon::ThreadPoolBuilder::new()
                    .num_threads(per_slot)
                    .thread_name(move |i| format!("railwear-slot{slot}-{i}"))
                    .build()
                    .map_err(std::io::Error::other)?,
            );
            tasks.push(tokio::spawn(slot_loop(shared.clone(), pool, stop.clone(), slot)));
        }
        Ok(Worker { tasks })
    }

    /// Wait for every slot to stop (after `stop` was set): running campaigns are checkpointed
    /// at their next step boundary and returned to the queue.
    pub async fn shutdown(self) {
        for t in self.tasks {
            let _ = t.await;
        }
    }
}

async fn recovery_loop(shared: Arc<Shared>, mut stop: watch::Receiver<bool>) {
    let every = (shared.config.lease / 2).max(Duration::from_millis(100));
    loop {
        match shared.store.recover_expired(shared.config.max_attempts).await {
            Ok(0) => {}
            Ok(n) => {
                tracing::info!("{n} campaign(s) with an expired lease recovered");
                shared.wake.notify_waiters();
            }
            Err(e) => tracing::error!("lease recovery: {e}"),
        }
        calibration::advance_all(&shared).await;
        tokio::select! {
            _ = tokio::time::sleep(every) => {}
            _ = stopped(&mut stop) => return,
        }
    }
}

async fn slot_loop(
    shared: Arc<Shared>,
    pool: Arc<rayon::ThreadPool>,
    mut stop: watch::Receiver<bool>,
    slot: usize,
) {
    loop {
        if *stop.borrow() {
            return;
        }
        let seq = shared.claim_seq.fetch_add(1, Ordering::Relaxed);
        let owner = format!("{}-s{slot}-c{seq}", shared.owner);
        let claimed = shared
            .store
            .claim(
                shared.runner.name(),
                &owner,
                shared.config.lease.as_secs_f64(),
                shared.config.max_attempts,
            )
            .await;
        match claimed {
            Ok(Some(c)) => {
                let id = c.id;
                tracing::info!(
                    "campaign {id} claimed (resume after step {:?}, attempt {})",
                    c.last_step,
                    c.attempts
                );
                let lease = Lease {
                    owner,
                    attempt: c.attempts,
                };
                run_one(&shared, &pool, c, lease, stop.clone()).await;
                shared.changed(id);
                calibration::advance_all(&shared).await;
            }
            Ok(None) => {
                tokio::select! {
                    _ = shared.wake.notified() => {}
                    _ = tokio::time::sleep(shared.config.poll) => {}
                    _ = stopped(&mut stop) => return,
                }
            }
            Err(e) => {
                tracing::error!("claim: {e}");
                tokio::time::sleep(shared.config.poll).await;
            }
        }
    }
}

/// Resolves once `stop` is true (or its sender is gone); holds no borrow guard across awaits.
async fn stopped(stop: &mut watch::Receiver<bool>) {
    let _ = stop.wait_for(|s| *s).await;
}

fn panic_message(p: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// What a committed step adds to its campaign's stored bytes: its metrics and wear
/// distribution, and each profile text not stored already — the store keeps a text once per
/// campaign, so one equal to another of this step or of the previous step (`previous`) is not
/// counted again. Notes are counted inside their texts (the store keeps them apart, once).
pub fn stored_bytes(rec: &StepRecord, previous: &[(String, String)]) -> u64 {
    let mut n = (rec.metrics.len() + rec.wear_distribution.len()) as u64;
    for (i, (_, text)) in rec.profiles.iter().enumerate() {
        let seen =
            rec.profiles[..i].iter().any(|(_, t)| t == text) || previous.iter().any(|(_, t)| t == text);
        if !seen {
            n += text.len() as u64;
        }
    }
    n
}

/// Mebibytes, for messages.
fn mib(bytes: u64) -> String {
    crate::error::Num((bytes as f64 / 1048576.0 * 10.0).round() / 10.0).to_string()
}

fn step_record(out: &StepOutput, secs: f64) -> Result<StepRecord, serde_json::Error> {
    let profiles = out
        .profiles
        .iter()
        .map(|(name, p)| Ok((name.clone(), serde_json::to_string(p)?)))
        .collect::<Result<Vec<_>, serde_json::Error>>()?;
    Ok(StepRecord {
        step: out.step,
        distance_m: out.distance_m,
        metrics: serde_json::to_string(&out.metrics)?,
        profiles,
        wear_distribution: serde_json::to_string(&out.wear_distribution)?,
        checkpoint: serde_json::to_string(&out.checkpoint.0)?,
        step_seconds: secs,
    })
}

async fn run_one(
    shared: &Arc<Shared>,
    pool: &rayon::ThreadPool,
    c: Claimed,
    lease: Lease,
    mut stop: watch::Receiver<bool>,
) {
    let id = c.id;
    let lease_s = shared.config.lease.as_secs_f64();
    let store = &shared.store;
    let lease_ref = &lease;
    let fail = |msg: String| async move {
        tracing::error!("campaign {id} failed: {msg}");
        if let Err(e) = store.finish(id, lease_ref, Status::Failed, Some(&msg)).await {
            tracing::error!("campaign {id}: recording the failure: {e}");
        }
    };
    let spec = match serde_json::from_str(&c.spec) {
        Ok(spec) => ValidSpec {
            spec,
            total_distance_m: c.total_distance_m,
        },
        Err(e) => return fail(format!("stored spec is not JSON: {e}")).await,
    };
    let resume = match c.checkpoint.as_deref().map(serde_json::from_str) {
        None => None,
        Some(Ok(v)) => Some(Checkpoint(v)),
        Some(Err(e)) => return fail(format!("stored checkpoint is not JSON: {e}")).await,
    };
    // What the campaign already takes in the store (a resumed one), counted on from here.
    let mut stored: u64 = if c.last_step.is_some() {
        match store.storage(id).await {
            Ok(u) => (u.step_bytes + u.profile_bytes + u.notes_bytes).max(0) as u64,
            Err(e) => {
                tracing::error!("campaign {id}: reading its storage: {e}");
                0
            }
        }
    } else {
        0
    };
    let mut previous: Vec<(String, String)> = Vec::new();
    let cancel = Arc::new(CancelSignal::default());
    let stop_flag = Arc::new(AtomicBool::new(false));
    shared
        .cancels
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .insert(id, cancel.clone());
    let (tx, mut rx) = mpsc::channel::<Msg>(1);
    {
        let runner = shared.runner.clone();
        let cancel = cancel.clone();
        let stop_flag = stop_flag.clone();
        pool.spawn(move || {
            let mut last = Instant::now();
            let step_tx = tx.clone();
            let mut sink = |out: StepOutput| {
                let secs = last.elapsed().as_secs_f64();
                if step_tx.blocking_send(Msg::Step(Box::new(out), secs)).is_err() {
                    return Control::Stop;
                }
                last = Instant::now();
                if stop_flag.load(Ordering::SeqCst) {
                    Control::Stop
                } else {
                    Control::Continue
                }
            };
            let r = std::panic::catch_unwind(AssertUnwindSafe(|| {
                runner.run(&spec, resume.as_ref(), &mut sink, &cancel.flag)
            }))
            .map_err(panic_message);
            let _ = tx.blocking_send(Msg::End(r));
        });
    }
    let mut heartbeat = tokio::time::interval(shared.config.lease / 3);
    heartbeat.tick().await;
    let grace = tokio::time::sleep(Duration::from_secs(86_400 * 365));
    tokio::pin!(grace);
    let mut lost = false;
    let mut stopping = false;
    let mut last_progress: Option<Instant> = None;
    // Why the loop ended before the runner did: cancelled, or the stop grace ran out.
    enum Early {
        Cancel,
        Grace,
    }
    let mut early = None;
    let end = loop {
        tokio::select! {
            msg = rx.recv() => match msg {
                Some(Msg::Step(out, secs)) => {
                    if lost {
                        continue;
                    }
                    let rec = match step_record(&out, secs) {
                        Ok(r) => r,
                        Err(e) => {
                            stop_flag.store(true, Ordering::SeqCst);
                            lost = true;
                            fail(format!("step {} could not be serialised: {e}", out.step)).await;
                            continue;
                        }
                    };
                    let adds = stored_bytes(&rec, &previous);
                    let cap = shared.config.max_campaign_bytes;
                    if stored.saturating_add(adds) > cap {
                        stop_flag.store(true, Ordering::SeqCst);
                        lost = true;
                        fail(format!(
                            "step {} would take the campaign's stored data to {} MiB, over the cap of {} MiB \
                             per campaign (steps computed before are kept); fewer points in the profiles, a \
                             coarser wear.grid_spacing_mm or fewer steps store less",
                            out.step,
                            mib(stored.saturating_add(adds)),
                            mib(cap)
                        ))
                        .await;
                        continue;
                    }
                    let last_step = out.distance_m >= c.total_distance_m;
                    let write_progress = last_step
                        || last_progress.is_none_or(|t| t.elapsed() >= shared.config.progress_interval);
                    match store.commit_step(id, &lease, lease_s, &rec, write_progress).await {
                        Ok(true) => {
                            stored += adds;
                            previous = rec.profiles;
                            // Step 0 (distance 0) gives no ETA yet: the next step writes one.
                            if write_progress && out.distance_m > 0.0 {
                                last_progress = Some(Instant::now());
                            }
                            shared.stats.record(secs);
                            shared.changed(id);
                        }
                        Ok(false) => {
                            tracing::warn!("campaign {id}: lease lost (attempt {}), stopping", lease.attempt);
                            lost = true;
                            stop_flag.store(true, Ordering::SeqCst);
                        }
                        Err(e) => {
                            // The lease will expire and another attempt resumes from the last
                            // committed step.
                            tracing::error!("campaign {id}: committing step {}: {e}", out.step);
                            lost = true;
                            stop_flag.store(true, Ordering::SeqCst);
                        }
                    }
                }
                Some(Msg::End(r)) => break Some(r),
                None => break None,
            },
            _ = heartbeat.tick() => {
                match store.heartbeat(id, &lease, lease_s).await {
                    Ok(None) => {
                        tracing::warn!("campaign {id}: lease lost (attempt {}), stopping", lease.attempt);
                        lost = true;
                        stop_flag.store(true, Ordering::SeqCst);
                    }
                    Ok(Some(true)) => {
                        cancel.flag.store(true, Ordering::SeqCst);
                        if !lost {
                            early = Some(Early::Cancel);
                            break None;
                        }
                    }
                    Ok(Some(false)) => {}
                    Err(e) => tracing::error!("campaign {id}: heartbeat: {e}"),
                }
                if lost {
                    break None;
                }
            }
            _ = cancel.notify.notified() => {
                if !lost {
                    early = Some(Early::Cancel);
                    break None;
                }
            }
            _ = stopped(&mut stop), if !stopping => {
                stopping = true;
                stop_flag.store(true, Ordering::SeqCst);
                grace.as_mut().reset(tokio::time::Instant::now() + shared.config.stop_grace);
            }
            _ = &mut grace, if stopping => {
                early = Some(Early::Grace);
                break None;
            }
        }
    };
    shared
        .cancels
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .remove(&id);
    if lost {
        return;
    }
    // Ending early leaves the runner to finish its step on the rayon pool; its output is dropped
    // (the channel is closed) and its sink answers Stop.
    cancel.flag.store(true, Ordering::SeqCst);
    stop_flag.store(true, Ordering::SeqCst);
    let stopped = matches!(end, Some(Ok(Ok(RunEnd::Stopped)))) || matches!(early, Some(Early::Grace));
    let result = match (early, end) {
        (Some(Early::Cancel), _) => {
            tracing::info!("campaign {id} cancelled");
            store.finish(id, &lease, Status::Cancelled, None).await
        }
        (Some(Early::Grace), _) => {
            tracing::info!(
                "campaign {id} returned to the queue at its last committed step (stop grace over)"
            );
            store.release(id, &lease).await
        }
        (None, Some(Ok(Ok(RunEnd::Completed { limit })))) => {
            let limit = limit.map(|l| l.to_string());
            store
                .finish_with_limit(id, &lease, Status::Succeeded, None, limit.as_deref())
                .await
        }
        (None, Some(Ok(Ok(RunEnd::MaxSteps)))) => {
            store
                .finish_with_limit(id, &lease, Status::Succeeded, None, Some(MAX_STEPS_END))
                .await
        }
        (None, Some(Ok(Ok(RunEnd::Cancelled)))) => store.finish(id, &lease, Status::Cancelled, None).await,
        (None, Some(Ok(Ok(RunEnd::Stopped)))) => {
            tracing::info!("campaign {id} checkpointed and returned to the queue");
            store.release(id, &lease).await
        }
        (None, Some(Ok(Err(e)))) => {
            let msg = if e.partial {
                format!("{} (steps computed before the failure are kept)", e.message)
            } else {
                e.message
            };
            store.finish(id, &lease, Status::Failed, Some(&msg)).await
        }
        (None, Some(Err(p))) => {
            store
                .finish(
                    id,
                    &lease,
                    Status::Failed,
                    Some(&format!("the campaign runner panicked: {p}")),
                )
                .await
        }
        (None, None) => {
            store
                .finish(
                    id,
                    &lease,
                    Status::Failed,
                    Some("the campaign runner ended without a result"),
                )
                .await
        }
    };
    match result {
        Ok(true) if !stopped => {
            shared.stats.finished.fetch_add(1, Ordering::Relaxed);
        }
        Ok(_) => {}
        Err(e) => tracing::error!("campaign {id}: recording its end: {e}"),
    }
}
