//! Helpers shared by the run tests (each file uses some of them): inputs from TOML text and a
//! silent observer.
#![allow(dead_code)]

use granseg_core::{Config, Parameters};
use granseg_sim::{Observer, Outcome};

pub struct Silent;

impl Observer for Silent {
    fn progress(&self, _: u64, _: u64, _: &str) {}
    fn message(&self, _: &str) {}
}

/// Parameters from a TOML text.
pub fn params(text: &str) -> Parameters {
    Parameters::new(&Config::from_toml(text).expect("valid TOML")).expect("valid parameters")
}

/// A slab input; `extra` is appended (more tables).
#[allow(clippy::too_many_arguments)]
pub fn input(case: &str, alpha: f64, alpha0: f64, mu: f64, h: f64, t_ratio: f64, run: &str, extra: &str) -> String {
    format!(
        "engine = \"dsmc\"\ncase = \"{case}\"\nseed = 7\n[gas]\nalpha = {alpha}\n[impurity]\nalpha0 = {alpha0}\nmu = {mu}\nomega = 1.0\n\
         [geometry]\nh = {h}\nt_ratio = {t_ratio}\n[run]\n{run}\n{extra}"
    )
}

pub fn run(p: &Parameters) -> Outcome {
    granseg_sim::run(p, &Silent).expect("run")
}

/// The summary as summary.json has it (the tests read the keys a user reads).
pub fn json(o: &Outcome) -> serde_json::Value {
    serde_json::to_value(&o.summary).expect("a summary serialises")
}

pub fn num(o: &Outcome, key: &str) -> f64 {
    let s = json(o);
    s[key].as_f64().unwrap_or_else(|| panic!("{key} missing: {s}"))
}

pub fn theory(o: &Outcome, key: &str) -> f64 {
    json(o)["theory"][key]
        .as_f64()
        .unwrap_or_else(|| panic!("theory.{key} missing"))
}
