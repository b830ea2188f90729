//! Runs the scenarios (the paper's circle and rectangle, the circle with the tool held at one
//! orientation, and the workcell) and prints their metrics ([`ScenarioMetrics`], the record the
//! Python package's `rnnik.metrics` gives too).
//!
//! `cargo run --release --example scenarios -- --json` prints one JSON object per scenario, one
//! per line; without `--json` a table. `--integrator dopri5|rosenbrock` picks the integrator,
//! `--scenario NAME` (repeatable) the scenarios.

use rnnik_core::IntegratorKind;
use rnnik_core::scenarios::{MetricValue, ScenarioMetrics, all_scenarios};
use serde_json::{Map, Value, json};

/// A number as JSON, null when it is NaN or infinite (JSON has no such numbers).
fn finite(value: f64) -> Value {
    if value.is_finite() { json!(value) } else { Value::Null }
}

fn to_json(metrics: &ScenarioMetrics) -> Value {
    let mut row = Map::new();
    for (key, value) in metrics.entries() {
        let value = match value {
            MetricValue::Text(text) => json!(text),
            MetricValue::Count(count) => json!(count),
            MetricValue::Number(number) => finite(number),
            MetricValue::ByKind(by_kind) => {
                Value::Object(by_kind.into_iter().map(|(kind, v)| (kind.to_string(), finite(v))).collect())
            }
        };
        row.insert(key.to_string(), value);
    }
    Value::Object(row)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let as_json = args.iter().any(|a| a == "--json");
    let kind = match args.iter().position(|a| a == "--integrator") {
        Some(i) => match args.get(i + 1).map(|name| IntegratorKind::from_name(name)) {
            Some(Ok(kind)) => kind,
            Some(Err(e)) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
            None => {
                eprintln!("error: --integrator needs a name ({})", IntegratorKind::NAMES);
                std::process::exit(2);
            }
        },
        None => IntegratorKind::default(),
    };
    // `--scenario NAME` (repeatable) picks scenarios; without it every one runs.
    let picked: Vec<&str> = args.windows(2).filter(|w| w[0] == "--scenario").map(|w| w[1].as_str()).collect();
    for scenario in all_scenarios().into_iter().filter(|s| picked.is_empty() || picked.contains(&s.name)) {
        match scenario.run(kind) {
            Ok(run) if as_json => println!("{}", to_json(&run.metrics)),
            Ok(run) => {
                println!("{}", scenario.name);
                if let Value::Object(map) = to_json(&run.metrics) {
                    for (key, value) in map {
                        println!("  {key:<34} {value}");
                    }
                }
            }
            Err(e) => {
                eprintln!("error in scenario {}: {e}", scenario.name);
                std::process::exit(1);
            }
        }
    }
}
