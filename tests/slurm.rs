//! End to end on a real scheduler: starts a single-node Slurm cluster from
//! Debian's packages (slurm-wlm, munge) on loopback, in a temporary folder,
//! runs a small study as a 4-task job array with examples/slurm/study-array.sh,
//! merges the shards in a dependent job (`sbatch --dependency=afterok`), and
//! checks that the merged results.csv equals a single-process run row for row.
//!
//! Needs root (slurmd launches jobs as root here) and the Slurm and MUNGE
//! daemons (`apt-get install slurm-wlm munge`; scripts/test installs them when
//! run as root). Without them the test fails and says why; set
//! BALLPASS_SKIP_SLURM=1 to skip it instead.
//!
//! Nothing is left behind: every command runs under a timeout, jobs are
//! cancelled and the daemons this test started (munged, slurmctld, slurmd,
//! each with its own socket, ports, state and spool folders under the
//! temporary folder) are stopped by pid when the test ends, passes or fails.

#![cfg(unix)]

use std::fs;
use std::io::Read;
use std::os::unix::fs::PermissionsExt;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const BALLPASS: &str = env!("CARGO_BIN_EXE_ballpass");
const SHARDS: usize = 4;
const SKIP_VAR: &str = "BALLPASS_SKIP_SLURM";

/// How long the array and the merge job may take together.
const JOBS_LIMIT: Duration = Duration::from_secs(300);

fn skip_hint() -> String {
    format!("set {SKIP_VAR}=1 to skip this test")
}

/// A program on PATH or in the sbin folders (which a non-login root shell may lack).
fn find(prog: &str) -> Option<PathBuf> {
    let path = std::env::var("PATH").unwrap_or_default();
    let found = path
        .split(':')
        .chain(["/usr/sbin", "/sbin", "/usr/bin", "/bin", "/usr/local/sbin", "/usr/local/bin"])
        .filter(|d| !d.is_empty())
        .map(|d| Path::new(d).join(prog))
        .find(|p| p.is_file());
    found
}

struct Bins {
    munged: PathBuf,
    slurmctld: PathBuf,
    slurmd: PathBuf,
    sbatch: PathBuf,
    squeue: PathBuf,
    sinfo: PathBuf,
    scancel: PathBuf,
}

/// The programs, or why this machine cannot run the test.
fn prerequisites() -> Result<Bins, String> {
    let progs = ["munged", "slurmctld", "slurmd", "sbatch", "squeue", "sinfo", "scancel"];
    let missing: Vec<&str> = progs.iter().copied().filter(|p| find(p).is_none()).collect();
    if !missing.is_empty() {
        let how = if unsafe { libc::geteuid() } == 0 && find("apt-get").is_some() {
            "install them with `apt-get install -y slurm-wlm munge` (scripts/test does this)"
        } else if find("apt-get").is_none() {
            "this machine has no apt-get to install Debian's slurm-wlm and munge packages"
        } else {
            "install Debian's slurm-wlm and munge packages as root (scripts/test does this when run as root)"
        };
        return Err(format!("Slurm is not installed: {} not found; {how}", missing.join(", ")));
    }
    if unsafe { libc::geteuid() } != 0 {
        return Err("the single-node Slurm cluster runs its daemons as root (SlurmdUser=root launches the jobs); run the tests as root".into());
    }
    let b = |p: &str| find(p).expect("checked above");
    Ok(Bins {
        munged: b("munged"),
        slurmctld: b("slurmctld"),
        slurmd: b("slurmd"),
        sbatch: b("sbatch"),
        squeue: b("squeue"),
        sinfo: b("sinfo"),
        scancel: b("scancel"),
    })
}

struct Out {
    ok: bool,
    status: String,
    stdout: String,
    stderr: String,
}

/// Runs a command to completion, killing it after `limit`.
fn run(cmd: &mut Command, limit: Duration) -> Out {
    cmd.stdin(Stdio::null()).stdout(Stdio::piped()).stderr(Stdio::piped());
    let what = format!("{cmd:?}");
    let mut child = match cmd.spawn() {
        Ok(c) => c,
        Err(e) => return Out { ok: false, status: format!("cannot start {what}: {e}"), stdout: String::new(), stderr: String::new() },
    };
    let reader = |r: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut s = String::new();
            if let Some(mut r) = r {
                let _ = r.read_to_string(&mut s);
            }
            s
        })
    };
    let out = reader(child.stdout.take().map(|r| Box::new(r) as Box<dyn Read + Send>));
    let err = reader(child.stderr.take().map(|r| Box::new(r) as Box<dyn Read + Send>));
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break Ok(s),
            Ok(None) if start.elapsed() > limit => {
                let _ = child.kill();
                let _ = child.wait();
                break Err(format!("timed out after {:.0} s", limit.as_secs_f64()));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(50)),
            Err(e) => break Err(e.to_string()),
        }
    };
    let (stdout, stderr) = (out.join().unwrap_or_default(), err.join().unwrap_or_default());
    match status {
        Ok(s) => Out { ok: s.success(), status: s.to_string(), stdout, stderr },
        Err(e) => Out { ok: false, status: e, stdout, stderr },
    }
}

fn tail(path: &Path, lines: usize) -> String {
    let text = fs::read_to_string(path).unwrap_or_else(|e| format!("(cannot read {}: {e})", path.display()));
    let v: Vec<&str> = text.lines().collect();
    v[v.len().saturating_sub(lines)..].join("\n")
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free loopback port")
}

fn short_hostname() -> String {
    let mut buf = [0u8; 256];
    let rc = unsafe { libc::gethostname(buf.as_mut_ptr() as *mut libc::c_char, buf.len()) };
    let name = if rc == 0 { String::from_utf8_lossy(&buf[..buf.iter().position(|&b| b == 0).unwrap_or(buf.len())]).to_string() } else { String::new() };
    let short = name.split('.').next().unwrap_or("").trim().to_string();
    if short.is_empty() {
        "localhost".into()
    } else {
        short
    }
}

/// A single-node cluster; stops what it started when dropped.
struct Cluster {
    root: PathBuf,
    conf: PathBuf,
    host: String,
    bins: Bins,
    /// (name, child, log file), in start order.
    daemons: Vec<(&'static str, Child, PathBuf)>,
}

impl Cluster {
    /// A client command (sbatch, squeue, ...) talking to this cluster only.
    fn client(&self, prog: &Path) -> Command {
        let mut c = Command::new(prog);
        for (k, _) in std::env::vars() {
            // An enclosing allocation or the user's defaults must not leak in.
            if k.starts_with("SLURM_") || k.starts_with("SBATCH_") || k.starts_with("SQUEUE_") || k.starts_with("SINFO_") {
                c.env_remove(k);
            }
        }
        c.env("SLURM_CONF", &self.conf);
        c
    }

    fn spawn_daemon(&mut self, name: &'static str, cmd: &mut Command) -> Result<(), String> {
        let log = self.root.join("log").join(format!("{name}.log"));
        let f = fs::File::create(&log).map_err(|e| e.to_string())?;
        let f2 = f.try_clone().map_err(|e| e.to_string())?;
        cmd.stdin(Stdio::null()).stdout(f).stderr(f2).env("SLURM_CONF", &self.conf).process_group(0);
        // Should this test process die without cleaning up, the daemon goes too.
        unsafe {
            cmd.pre_exec(|| {
                libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
                Ok(())
            });
        }
        let child = cmd.spawn().map_err(|e| format!("cannot start {name}: {e}"))?;
        self.daemons.push((name, child, log));
        Ok(())
    }

    /// Fails when a daemon has exited.
    fn check_daemons(&mut self) -> Result<(), String> {
        for (name, child, log) in &mut self.daemons {
            if let Ok(Some(s)) = child.try_wait() {
                return Err(format!("{name} exited ({s}); its log {}:\n{}", log.display(), tail(log, 40)));
            }
        }
        Ok(())
    }

    fn logs(&self) -> String {
        self.daemons.iter().map(|(n, _, log)| format!("--- {n} ({}):\n{}", log.display(), tail(log, 25))).collect::<Vec<_>>().join("\n")
    }

    fn start(bins: Bins, root: &Path) -> Result<Self, String> {
        let host = short_hostname();
        for d in ["munge", "state", "spool", "log", "cgroup", "runs", "jobs"] {
            fs::create_dir_all(root.join(d)).map_err(|e| e.to_string())?;
        }
        let mut c = Cluster { root: root.to_path_buf(), conf: root.join("slurm.conf"), host: host.clone(), bins, daemons: Vec::new() };
        let r = |p: &str| root.join(p).display().to_string();

        // MUNGE, with its own key and socket.
        fs::set_permissions(root.join("munge"), fs::Permissions::from_mode(0o700)).map_err(|e| e.to_string())?;
        let mut key = vec![0u8; 1024];
        fs::File::open("/dev/urandom").and_then(|mut f| f.read_exact(&mut key)).map_err(|e| format!("/dev/urandom: {e}"))?;
        let key_path = root.join("munge/munge.key");
        fs::write(&key_path, &key).map_err(|e| e.to_string())?;
        fs::set_permissions(&key_path, fs::Permissions::from_mode(0o600)).map_err(|e| e.to_string())?;
        let socket = root.join("munge/munge.socket");
        let munged = c.bins.munged.clone();
        c.spawn_daemon(
            "munged",
            Command::new(munged).args(["--foreground", "--force", "--num-threads=4"]).arg(format!("--socket={}", socket.display())).arg(format!("--key-file={}", key_path.display())).arg(format!("--pid-file={}", r("munge/munged.pid"))).arg(format!("--seed-file={}", r("munge/munged.seed"))),
        )?;
        let t = Instant::now();
        while !socket.exists() {
            c.check_daemons()?;
            if t.elapsed() > Duration::from_secs(15) {
                return Err(format!("munged did not create its socket within 15 s\n{}", c.logs()));
            }
            std::thread::sleep(Duration::from_millis(50));
        }

        // Slurm: one node on loopback; no cgroups, accounting or GRES. Slurm 22.05
        // always loads a cgroup plugin in slurmd: cgroup/v1 on an empty mount
        // point stays inert with proctrack/linuxproc and task/none, whatever the
        // host's cgroup version.
        let cpus = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
        let (ctld_port, slurmd_port) = (free_port(), free_port());
        let conf = format!(
            "# single-node test cluster written by tests/slurm.rs
ClusterName=ballpass-test
SlurmctldHost={host}(127.0.0.1)
SlurmctldPort={ctld_port}
SlurmdPort={slurmd_port}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket={socket}
CredType=cred/munge
StateSaveLocation={state}
SlurmdSpoolDir={spool}
SlurmctldPidFile={root}/slurmctld.pid
SlurmdPidFile={root}/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SchedulerParameters=kill_invalid_depend
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SlurmdParameters=config_overrides
ReturnToService=2
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=60
NodeName={host} NodeAddr=127.0.0.1 CPUs={cpus} RealMemory=500 State=UNKNOWN
PartitionName=test Nodes={host} Default=YES MaxTime=60 State=UP
",
            socket = socket.display(),
            state = r("state"),
            spool = r("spool"),
            root = root.display(),
        );
        fs::write(&c.conf, conf).map_err(|e| e.to_string())?;
        fs::write(root.join("cgroup.conf"), format!("CgroupPlugin=cgroup/v1\nCgroupMountpoint={}\nCgroupAutomount=no\n", r("cgroup"))).map_err(|e| e.to_string())?;

        let conf_arg = c.conf.display().to_string();
        let (ctld, slurmd) = (c.bins.slurmctld.clone(), c.bins.slurmd.clone());
        c.spawn_daemon("slurmctld", Command::new(ctld).args(["-D", "-f", &conf_arg]))?;
        c.spawn_daemon("slurmd", Command::new(slurmd).args(["-D", "-f", &conf_arg, "-N", &host]))?;

        // Up when the node reports idle.
        let t = Instant::now();
        loop {
            c.check_daemons()?;
            let o = run(c.client(&c.bins.sinfo).args(["-h", "-N", "-n", &host, "-o", "%T"]), Duration::from_secs(10));
            if o.ok && o.stdout.trim() == "idle" {
                break;
            }
            if t.elapsed() > Duration::from_secs(60) {
                return Err(format!("node {host} not idle within 60 s (sinfo: {} {} {})\n{}", o.status, o.stdout.trim(), o.stderr.trim(), c.logs()));
            }
            std::thread::sleep(Duration::from_millis(250));
        }
        Ok(c)
    }

    /// Submits a job; returns its id.
    fn sbatch(&self, args: &[String], env: &[(&str, String)]) -> Result<String, String> {
        let mut cmd = self.client(&self.bins.sbatch);
        cmd.arg("--parsable").args(args).current_dir(&self.root);
        for (k, v) in env {
            cmd.env(k, v);
        }
        let o = run(&mut cmd, Duration::from_secs(30));
        if !o.ok {
            return Err(format!("sbatch {args:?} failed ({}): {}{}", o.status, o.stdout, o.stderr));
        }
        Ok(o.stdout.trim().split(';').next().unwrap_or("").to_string())
    }

    /// States of a job's tasks, one per array task ("1 COMPLETED", ...).
    fn states(&self, job: &str) -> Result<Vec<(String, String)>, String> {
        let o = run(self.client(&self.bins.squeue).args(["-h", "-r", "-t", "all", "-j", job, "-o", "%K %T"]), Duration::from_secs(15));
        if !o.ok {
            return Err(format!("squeue -j {job}: {} {}", o.status, o.stderr.trim()));
        }
        Ok(o.stdout.lines().filter_map(|l| l.trim().split_once(' ').map(|(a, b)| (a.to_string(), b.trim().to_string()))).collect())
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        // Jobs first (slurmd leaves running steps alone when it stops), then the
        // daemons in reverse order: SIGTERM, then SIGKILL after 10 s.
        if self.daemons.iter_mut().any(|(n, c, _)| *n == "slurmctld" && matches!(c.try_wait(), Ok(None))) {
            let _ = run(self.client(&self.bins.scancel).args(["--user=root", "--quiet"]), Duration::from_secs(10));
            let t = Instant::now();
            while t.elapsed() < Duration::from_secs(10) {
                let o = run(self.client(&self.bins.squeue).args(["-h", "-o", "%i"]), Duration::from_secs(5));
                if !o.ok || o.stdout.trim().is_empty() {
                    break;
                }
                std::thread::sleep(Duration::from_millis(200));
            }
        }
        for (name, child, _) in self.daemons.iter_mut().rev() {
            if let Ok(None) = child.try_wait() {
                unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
                let t = Instant::now();
                while matches!(child.try_wait(), Ok(None)) && t.elapsed() < Duration::from_secs(10) {
                    std::thread::sleep(Duration::from_millis(50));
                }
                if let Ok(None) = child.try_wait() {
                    eprintln!("{name} ignored SIGTERM for 10 s; killing it");
                    let _ = child.kill();
                    let _ = child.wait();
                }
            }
            // Helpers left in the daemon's own process group (slurmscriptd, a step daemon).
            unsafe { libc::kill(-(child.id() as libc::pid_t), libc::SIGKILL) };
        }
    }
}

const STUDY: &str = r#"[study]
preset = "niu2015"
name = "slurm end-to-end"
samples = 2
seed = 11
chunk = 1

[overrides]
"defect.race" = "outer"
"defect.width_m" = 0.5e-3
"defect.depth_m" = 0.1e-3
"defect.angle_deg" = 100.0
"simulation.settle_s" = 0.002
"simulation.duration_s" = 0.004

[[sweep]]
key = "operating.shaft_rpm"
values = [6000, 12000]

[[sweep]]
key = "defect.race"
values = ["outer", "inner"]

[[random]]
key = "traction.mu_inf"
distribution = "uniform"
low = 0.04
high = 0.08
"#;
const VARIANTS: usize = 8;

fn chunk_files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir.join("chunks"))
        .map(|r| r.flatten().map(|e| e.file_name().to_string_lossy().to_string()).filter(|n| n.starts_with("chunk-") && n.ends_with(".json")).collect())
        .unwrap_or_default();
    v.sort();
    v
}

#[test]
fn a_study_as_a_slurm_job_array_merges_to_the_single_process_result() {
    if std::env::var(SKIP_VAR).is_ok_and(|v| v == "1") {
        eprintln!("skipped: {SKIP_VAR}=1 (the Slurm end-to-end test did not run)");
        return;
    }
    let bins = match prerequisites() {
        Ok(b) => b,
        Err(why) => panic!("cannot run the Slurm end-to-end test: {why}; {}", skip_hint()),
    };
    let started = Instant::now();
    let tmp = tempfile::Builder::new().prefix("ballpass-slurm-").tempdir().expect("temporary folder");
    let root = tmp.path().to_path_buf();
    let study = root.join("study.toml");
    fs::write(&study, STUDY).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/slurm/study-array.sh");
    assert!(script.is_file(), "{} is missing", script.display());

    // The single-process reference (no Slurm variables in its environment).
    let reference = root.join("reference");
    let mut cmd = Command::new(BALLPASS);
    cmd.args(["study", &study.display().to_string(), "--out", &reference.display().to_string(), "--backend", "cpu", "--shard", "1/1", "-q"]);
    for (k, _) in std::env::vars() {
        if k.starts_with("SLURM_") {
            cmd.env_remove(k);
        }
    }
    let o = run(&mut cmd, Duration::from_secs(300));
    assert!(o.ok, "single-process study failed ({}):\n{}\n{}", o.status, o.stdout, o.stderr);
    let t_reference = started.elapsed();

    let cluster = match Cluster::start(bins, &root) {
        Ok(c) => c,
        Err(why) => panic!("the single-node Slurm cluster did not start: {why}\n(needs root and Debian's slurm-wlm and munge; {})", skip_hint()),
    };
    let t_cluster = started.elapsed() - t_reference;
    eprintln!("cluster up on {} after {:.1} s", cluster.host, t_cluster.as_secs_f64());

    let runs = root.join("runs");
    let env: Vec<(&str, String)> = vec![
        ("STUDY", study.display().to_string()),
        ("OUT", runs.display().to_string()),
        ("BALLPASS", BALLPASS.to_string()),
        ("BALLPASS_BACKEND", "cpu".into()),
        ("BALLPASS_ARGS", "-q".into()),
        ("XDG_RUNTIME_DIR", root.display().to_string()),
    ];
    let jobs = root.join("jobs").display().to_string();
    // The script's #SBATCH defaults ask for a GPU and 4 CPUs per task; this node has neither.
    let array = cluster
        .sbatch(
            &[format!("--array=1-{SHARDS}"), "--gres=none".into(), "--cpus-per-task=1".into(), "--time=10".into(), format!("--output={jobs}/array-%A_%a.out"), script.display().to_string()],
            &env,
        )
        .unwrap_or_else(|e| panic!("{e}\n{}", cluster.logs()));
    let merged = runs.join("merged");
    let wrap = format!("'{BALLPASS}' merge '{}'/shard-* --out '{}'", runs.display(), merged.display());
    let merge = cluster
        .sbatch(&[format!("--dependency=afterok:{array}"), "--job-name=ballpass-merge".into(), "--time=5".into(), format!("--output={jobs}/merge-%j.out"), format!("--wrap={wrap}")], &env)
        .unwrap_or_else(|e| panic!("{e}\n{}", cluster.logs()));

    // Wait for the array, then the merge.
    let job_logs = || {
        let mut v: Vec<PathBuf> = fs::read_dir(root.join("jobs")).map(|r| r.flatten().map(|e| e.path()).collect()).unwrap_or_default();
        v.sort();
        v.iter().map(|p| format!("--- {}:\n{}", p.display(), tail(p, 20))).collect::<Vec<_>>().join("\n")
    };
    let terminal = ["COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "NODE_FAIL", "OUT_OF_MEMORY", "BOOT_FAIL", "DEADLINE", "PREEMPTED"];
    let t = Instant::now();
    let mut last = String::new();
    for (job, tasks) in [(&array, SHARDS), (&merge, 1)] {
        loop {
            let states = cluster.states(job).unwrap_or_else(|e| panic!("{e}\n{}", cluster.logs()));
            last = format!("job {job}: {states:?}");
            if let Some((k, s)) = states.iter().find(|(_, s)| terminal.contains(&s.as_str()) && s != "COMPLETED") {
                panic!("job {job} task {k} ended {s}\n{last}\n{}\n{}", job_logs(), cluster.logs());
            }
            if states.len() == tasks && states.iter().all(|(_, s)| s == "COMPLETED") {
                break;
            }
            if t.elapsed() > JOBS_LIMIT {
                panic!("the jobs did not finish within {} s: {last}\n{}\n{}", JOBS_LIMIT.as_secs(), job_logs(), cluster.logs());
            }
            std::thread::sleep(Duration::from_millis(500));
        }
    }
    let t_jobs = t.elapsed();
    let _ = last;

    // Every shard ran its own chunks (c mod 4 = K − 1), as the script's log says.
    for k in 1..=SHARDS {
        let got = chunk_files(&runs.join(format!("shard-{k}")));
        let want: Vec<String> = (0..VARIANTS).filter(|c| c % SHARDS == k - 1).map(|c| format!("chunk-{c:06}.json")).collect();
        assert_eq!(got, want, "shard {k} holds the wrong chunks\n{}", job_logs());
        let log = fs::read_to_string(root.join("jobs").join(format!("array-{array}_{k}.out"))).unwrap_or_default();
        assert!(log.contains(&format!("(shard {k}/{SHARDS})")), "array task {k}'s log does not name its shard:\n{log}");
    }

    // The merged table equals the single-process one, row for row.
    let read = |p: &Path| fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}\n{}", p.display(), job_logs()));
    let (want, got) = (read(&reference.join("results.csv")), read(&merged.join("results.csv")));
    let (want, got): (Vec<&str>, Vec<&str>) = (want.lines().collect(), got.lines().collect());
    assert_eq!(want.len(), VARIANTS + 1, "the reference table has {} rows, not {VARIANTS}", want.len() - 1);
    assert_eq!(got.len(), want.len(), "merged table: {} rows, reference {}", got.len() - 1, want.len() - 1);
    assert_eq!(got[0], want[0], "the columns differ");
    for (i, (g, w)) in got.iter().zip(&want).enumerate().skip(1) {
        assert_eq!(g, w, "row {i} differs between the merged and the single-process table");
    }
    let summary: serde_json::Value = serde_json::from_str(&read(&merged.join("summary.json"))).unwrap();
    assert_eq!(summary["complete"], serde_json::json!(true), "merged summary is not complete");
    assert_eq!(summary["variants"], serde_json::json!(VARIANTS));
    assert_eq!(summary["diverged"], serde_json::json!(0), "some variants diverged");

    drop(cluster);
    eprintln!(
        "slurm end to end: reference run {:.1} s, cluster start {:.1} s, array + merge {:.1} s, total {:.1} s (with shutdown)",
        t_reference.as_secs_f64(),
        t_cluster.as_secs_f64(),
        t_jobs.as_secs_f64(),
        started.elapsed().as_secs_f64()
    );
}
