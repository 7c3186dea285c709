//! ndo's side of the peer comparison (README.md beside this file): the
//! observer steps of ndo-core on the log peer.py writes, timed as harness.cpp
//! times the peer's, and their estimates.
//!
//! run.sh builds it as a standalone package outside the workspace (release
//! profile, as the workspace's) against ndo-core and ndo-alloc-count by path.
//!
//! ```text
//! ndo-peer-bench time LOG PASSES [ROUND]   median step time per observer, one JSON line each
//! ndo-peer-bench allocs LOG                heap allocations per step
//! ndo-peer-bench estimates LOG OUT.csv     each observer's estimate at every row of LOG
//! ```
//!
//! Each pass resets the observer and steps it once through every row, with
//! the public `Observer::step` (the guard's checks included); the passes of
//! the observers take turns.

use std::fs;
use std::hint::black_box;
use std::io::Write;
use std::process::ExitCode;
use std::time::Instant;

use ndo_core::nalgebra::{SVector, Vector2};
use ndo_core::{
    ChenObserver, DisturbanceModel, DisturbanceObserver, Gain, KalmanNoise, KalmanObserver, Method,
    MomentumObserver, TwoLinkArm, TwoLinkObserver,
};

ndo_alloc_count::install!();

const GAIN: f64 = 50.0;
const VELOCITY_NOISE: f64 = 0.01;
const DISTURBANCE_RATE: f64 = 1.0;

/// The log: θ, θ̇ and the input held from each sample on (ndo's u).
struct Log {
    dt: f64,
    t: Vec<f64>,
    theta: Vec<Vector2<f64>>,
    dtheta: Vec<Vector2<f64>>,
    u: Vec<Vector2<f64>>,
}

fn read_log(path: &str) -> Result<Log, String> {
    let text = fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let mut dt = None;
    let mut arm = None;
    let mut names: Option<Vec<String>> = None;
    let mut log = Log {
        dt: 0.0,
        t: Vec::new(),
        theta: Vec::new(),
        dtheta: Vec::new(),
        u: Vec::new(),
    };
    for line in text.lines() {
        if let Some(rest) = line.strip_prefix("# arm") {
            arm = Some(pairs(rest)?);
        } else if let Some(rest) = line.strip_prefix("# dt=") {
            dt = Some(rest.trim().parse::<f64>().map_err(|e| e.to_string())?);
        } else if let Some(cols) = &names {
            let fields: Vec<f64> = line
                .split(',')
                .map(|f| f.parse::<f64>().map_err(|e| e.to_string()))
                .collect::<Result<_, _>>()?;
            let at = |name: &str| -> Result<f64, String> {
                let i = cols
                    .iter()
                    .position(|c| c == name)
                    .ok_or(format!("no column {name}"))?;
                Ok(fields[i])
            };
            log.t.push(at("t")?);
            log.theta.push(Vector2::new(at("theta1")?, at("theta2")?));
            log.dtheta
                .push(Vector2::new(at("dtheta1")?, at("dtheta2")?));
            log.u.push(Vector2::new(at("u1")?, at("u2")?));
        } else {
            names = Some(line.split(',').map(str::to_owned).collect());
        }
    }
    log.dt = dt.ok_or("no dt")?;
    // The log's arm must be the one ndo's observers run on.
    let arm = arm.ok_or("no arm")?;
    let ours = TwoLinkArm::<f64>::default();
    let expected = [
        ("j1", ours.j1()),
        ("j2", ours.j2()),
        ("j3", ours.j3()),
        ("x", ours.x()),
        ("g1", ours.g1()),
        ("g2", ours.g2()),
    ];
    for (name, value) in expected {
        let logged = arm
            .iter()
            .find(|(n, _)| n == name)
            .map(|p| p.1)
            .ok_or(format!("arm: no {name}"))?;
        if logged != value {
            return Err(format!("arm: {name} = {logged} in the log, {value} in ndo"));
        }
    }
    Ok(log)
}

fn pairs(text: &str) -> Result<Vec<(String, f64)>, String> {
    text.split_whitespace()
        .map(|w| {
            let (k, v) = w.split_once('=').ok_or(format!("not key=value: {w}"))?;
            Ok((k.to_owned(), v.parse::<f64>().map_err(|e| e.to_string())?))
        })
        .collect()
}

/// ndo's observers at the comparison's gains.
struct Observers {
    momentum: MomentumObserver<f64, TwoLinkArm<f64>, 2>,
    chen_ci: ChenObserver<f64, TwoLinkArm<f64>, 2>,
    chen_paper: TwoLinkObserver<f64>,
    kalman: KalmanObserver<f64, TwoLinkArm<f64>, 2>,
}

impl Observers {
    fn new(dt: f64) -> Result<Self, ndo_core::Error> {
        let arm = TwoLinkArm::<f64>::default();
        let noise = KalmanNoise {
            velocity_noise: SVector::repeat(VELOCITY_NOISE),
            disturbance_rate: SVector::repeat(DISTURBANCE_RATE),
            model: DisturbanceModel::RandomWalk,
        };
        Ok(Self {
            momentum: MomentumObserver::momentum(arm, GAIN, dt)?,
            chen_ci: ChenObserver::new(arm, Gain::scaled_identity(GAIN)?, dt, Method::Foh)?,
            chen_paper: TwoLinkObserver::paper(arm, GAIN, dt, Method::Foh)?,
            kalman: KalmanObserver::kalman(arm, noise, SVector::zeros(), dt)?,
        })
    }
}

const NAMES: [&str; 4] = ["momentum", "chen_cI", "chen_paper", "kalman"];

/// Runs `body` with `i`, `name` and `o` bound to each observer's index, name
/// and `&mut` observer in turn (monomorphized, so every step is a direct call).
macro_rules! each_observer {
    ($obs:expr, |$i:ident, $name:ident, $o:ident| $body:expr) => {{
        each_observer!(@one $obs, 0, momentum, |$i, $name, $o| $body);
        each_observer!(@one $obs, 1, chen_ci, |$i, $name, $o| $body);
        each_observer!(@one $obs, 2, chen_paper, |$i, $name, $o| $body);
        each_observer!(@one $obs, 3, kalman, |$i, $name, $o| $body);
    }};
    (@one $obs:expr, $index:expr, $field:ident, |$i:ident, $name:ident, $o:ident| $body:expr) => {{
        let $i: usize = $index;
        let $name = NAMES[$i];
        let $o = &mut $obs.$field;
        $body
    }};
}

/// Steps `obs` through rows `from..` of the log after a reset: d̂_k =
/// step(θ_k, θ̇_k, u_{k−1}). Returns the sum of d̂_1 over the rows.
#[inline(always)]
fn pass<O: DisturbanceObserver<f64, 2>>(obs: &mut O, log: &Log, from: usize) -> f64 {
    let mut keep = 0.0;
    let mut held = if from == 0 {
        Vector2::zeros()
    } else {
        log.u[from - 1]
    };
    for k in from..log.t.len() {
        let d = obs
            .step(log.theta[k], log.dtheta[k], held)
            .expect("an ordinary sample");
        keep += d[0];
        held = log.u[k];
    }
    keep
}

/// One timed pass: ns per step.
fn time_pass<O: DisturbanceObserver<f64, 2>>(obs: &mut O, log: &Log) -> f64 {
    obs.reset();
    let start = Instant::now();
    let keep = pass(obs, log, 0);
    let ns = start.elapsed().as_nanos() as f64;
    black_box(keep);
    ns / log.t.len() as f64
}

fn quantile(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let pos = p * (s.len() - 1) as f64;
    let lo = pos.floor() as usize;
    let hi = (lo + 1).min(s.len() - 1);
    s[lo] + (pos - lo as f64) * (s[hi] - s[lo])
}

fn run_time(log: &Log, passes: usize, round: i64) -> Result<(), String> {
    let mut obs = Observers::new(log.dt).map_err(|e| e.to_string())?;
    let mut ns: [Vec<f64>; 4] = Default::default();
    each_observer!(obs, |_i, _name, o| {
        time_pass(o, log);
    }); // warm-up
    for _ in 0..passes {
        each_observer!(obs, |i, _name, o| {
            ns[i].push(time_pass(o, log));
        });
    }
    for (name, v) in NAMES.iter().zip(&ns) {
        println!(
            "{{\"impl\": \"ndo_rust\", \"observer\": \"{name}\", \"round\": {round}, \
             \"median_ns\": {:.3}, \"q1_ns\": {:.3}, \"q3_ns\": {:.3}, \"passes\": {passes}, \
             \"steps_per_pass\": {}}}",
            quantile(v, 0.5),
            quantile(v, 0.25),
            quantile(v, 0.75),
            log.t.len()
        );
    }
    Ok(())
}

fn run_allocs(log: &Log) -> Result<(), String> {
    let mut obs = Observers::new(log.dt).map_err(|e| e.to_string())?;
    each_observer!(obs, |_i, name, o| {
        o.reset();
        pass(o, log, 0);
        o.reset();
        // The first sample only records; count the steps after it.
        o.step(log.theta[0], log.dtheta[0], Vector2::zeros())
            .expect("an ordinary sample");
        let n = ndo_alloc_count::allocations_of(|| {
            black_box(pass(o, log, 1));
        });
        println!(
            "{{\"impl\": \"ndo_rust\", \"observer\": \"{name}\", \"allocs_per_step\": {:.3}}}",
            n as f64 / (log.t.len() - 1) as f64
        );
    });
    Ok(())
}

fn run_estimates(log: &Log, out: &str) -> Result<(), String> {
    let mut obs = Observers::new(log.dt).map_err(|e| e.to_string())?;
    let mut columns: Vec<Vec<Vector2<f64>>> = Vec::new();
    each_observer!(obs, |_i, _name, o| {
        let mut held = Vector2::zeros();
        let mut col = Vec::with_capacity(log.t.len());
        for k in 0..log.t.len() {
            col.push(
                o.step(log.theta[k], log.dtheta[k], held)
                    .expect("an ordinary sample"),
            );
            held = log.u[k];
        }
        columns.push(col);
    });
    let mut text = String::from("t");
    for name in NAMES {
        text.push_str(&format!(",{name}1,{name}2"));
    }
    text.push('\n');
    for k in 0..log.t.len() {
        // {:?} prints the shortest string that reads back as the same f64.
        text.push_str(&format!("{:?}", log.t[k]));
        for col in &columns {
            text.push_str(&format!(",{:?},{:?}", col[k][0], col[k][1]));
        }
        text.push('\n');
    }
    fs::File::create(out)
        .and_then(|mut f| f.write_all(text.as_bytes()))
        .map_err(|e| format!("{out}: {e}"))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().collect();
    let result = match args.iter().map(String::as_str).collect::<Vec<_>>()[1..] {
        ["time", log, passes] | ["time", log, passes, _] => read_log(log).and_then(|log| {
            let passes = passes.parse().map_err(|_| "PASSES: a count")?;
            let round = args
                .get(4)
                .map_or(Ok(0), |r| r.parse())
                .map_err(|_| "ROUND")?;
            run_time(&log, passes, round)
        }),
        ["allocs", log] => read_log(log).and_then(|log| run_allocs(&log)),
        ["estimates", log, out] => read_log(log).and_then(|log| run_estimates(&log, out)),
        _ => Err(
            "usage: ndo-peer-bench time LOG PASSES [ROUND] | allocs LOG | \
                  estimates LOG OUT.csv"
                .into(),
        ),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
