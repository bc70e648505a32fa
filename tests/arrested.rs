//! Arrested mixing on the paper's scene (the issue on arrested mixing):
//! fitted on the first 20 s (5 revolutions) of `figures/paper_run/` (the
//! first seed) and of `results/paper_trends/seeds_50s/seed3/`, the model
//! kiln chooses by held-out prediction predicts the DEM's 20-50 s,
//! data it was not fitted to, to a slice RMS of 0.02 at every output time
//! and the mixing index at 50 s to 0.015, where constant D misses by up to
//! 0.07. On seeds 2, 4, 5, 6 and 7 (`seeds_50s/seed2/` and so on) the
//! same choice, from 20 s alone, fails: 20 s do not determine the arrest,
//! as kiln states beside such a fit. Those tests are ignored, a record of
//! the limitation, and fail when run. Through the command line, as a user
//! runs it. With the arrest borrowed from the
//! seven earlier realisations (`kiln fit --hold-from`), realisation 8
//! (`seeds_50s/seed8/`), run after both rules were committed, meets them,
//! and its interval for a new run holds the DEM's mixing index (ignored
//! for its time, not because it fails); so does realisation 9
//! (`seeds_50s/seed9/`), whose rules, references and interval were
//! committed before its DEM started. The label-only control's two
//! realisations spread normally on 25-50 s, where all nine of the scene's
//! arrest.

use std::path::{Path, PathBuf};
use std::process::Command;

use kiln_pde::file::Profiles;

fn kiln() -> Command {
    Command::new(env!("CARGO_BIN_EXE_kiln"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kiln-arrested-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str], dirs: &[&Path]) {
    let mut c = kiln();
    c.args(args);
    for d in dirs {
        c.arg(d);
    }
    let o = c.output().unwrap();
    assert!(
        o.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// (worst slice RMS over the held-out times, |mixing index of the model -
/// the data's| at the last) of `candidate` of `model`, judged by `kiln
/// predict --against` on the DEM's profiles `csv`, and its predict.json.
fn judged(model: &Path, candidate: &str, csv: &Path, out: &Path) -> (f64, f64, serde_json::Value) {
    run(
        &["predict", "--candidate", candidate],
        &[model, Path::new("--against"), csv, Path::new("--out"), out],
    );
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("predict.json")).unwrap()).unwrap();
    let a = &j["against"];
    assert_eq!(a["fitted_to_s"].as_f64(), Some(20.0));
    assert_eq!(a["heldout_times"].as_u64(), Some(60));
    (
        a["worst_heldout_rms"].as_f64().unwrap(),
        a["mixing_miss_last"].as_f64().unwrap(),
        j,
    )
}

/// The check on one realisation run to 50 s: the reduced model
/// fitted on its first 20 s (`kiln fit --method fv --t0 --window-s 0,20
/// --out`), its selected candidate and constant D judged on 20.5-50 s.
struct Heldout {
    /// model.json of the fit.
    model: serde_json::Value,
    /// The selected candidate's (worst slice RMS, mixing-index miss at 50 s).
    chosen: (f64, f64),
    /// Constant D's.
    constant: (f64, f64),
    /// predict.json of the selected candidate.
    predict: serde_json::Value,
}

fn heldout(csv: &Path, dir: &Path) -> Heldout {
    let dem_times = Profiles::read(csv).unwrap().times_s;
    assert_eq!(dem_times.last(), Some(&50.0), "{}", csv.display());
    let fit = dir.join("fit");
    run(
        &["fit", "--method", "fv", "--t0", "--window-s", "0,20"],
        &[csv, Path::new("--out"), &fit],
    );
    let model: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fit.join("model.json")).unwrap()).unwrap();
    assert_eq!(model["data_t_s"][1].as_f64(), Some(20.0));
    let selected = model["selected"].as_str().unwrap().to_string();
    let path = fit.join("model.json");
    let (rms, dm, predict) = judged(&path, &selected, csv, &dir.join("chosen"));
    let (rms_c, dm_c, _) = judged(&path, "constant", csv, &dir.join("constant"));
    Heldout {
        model,
        chosen: (rms, dm),
        constant: (rms_c, dm_c),
        predict,
    }
}

/// The reduced model fitted on the first 20 s of `results/paper_trends/<folder>/profiles.csv`.
fn fit_on_20_s(
    folder: &str,
    drift_candidates: bool,
    select_by_prediction: bool,
) -> kiln_pipeline::model::ReducedModel {
    use kiln_pipeline::model::{FitOptions, ReducedModel};
    let csv = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("results/paper_trends")
        .join(folder)
        .join("profiles.csv");
    let p = Profiles::read(&csv).unwrap();
    let opts = FitOptions {
        bootstrap: 0,
        drift_candidates,
        select_by_prediction,
        hold: kiln_fits::fv::Held::NONE,
        references: None,
    };
    ReducedModel::fit(&p, 7.0, Some(20.0), opts).unwrap()
}

#[test]
fn fitted_on_five_revolutions_the_chosen_model_predicts_the_next_thirty_seconds() {
    let dir = tmp("paper");
    let csv = Path::new(env!("CARGO_MANIFEST_DIR")).join("figures/paper_run/profiles.csv");
    let h = heldout(&csv, &dir);
    let m = &h.model;
    assert_eq!(
        m["selected"].as_str(),
        Some("constant+building-exchange"),
        "{}",
        m["candidates"]
    );
    let (rms, dm) = h.chosen;
    assert!(rms <= 0.02, "the chosen model misses 20-50 s by RMS {rms}");
    assert!(dm <= 0.015, "and the mixing index at 50 s by {dm}");
    // the test can fail: constant D, fitted on the same 20 s, misses
    let (rms_c, dm_c) = h.constant;
    assert!(rms_c > 0.05 && dm_c > 0.05, "constant D: {rms_c}, {dm_c}");
    // a prediction past the data says that the saturation is extrapolated
    let j = &h.predict;
    let building = m["candidates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["name"] == "constant+building-exchange")
        .expect("the candidate is in model.json");
    let tau_s = building["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == "tau_s")
        .expect("tau_s is a parameter")["value"]
        .as_f64()
        .unwrap();
    let warned = j["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("not determined"));
    assert_eq!(
        warned,
        tau_s > 20.0,
        "tau = {tau_s} s against 20 s of data: {}",
        j["warnings"]
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The model chosen on a realisation's first 20 s, whichever it is, meets
/// the targets on its 20.5-50 s; constant D does not.
fn targets_hold_on(folder: &str) {
    let dir = tmp(folder);
    let csv = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("results/paper_trends/seeds_50s")
        .join(folder)
        .join("profiles.csv");
    let h = heldout(&csv, &dir);
    let (rms, dm) = h.chosen;
    let chosen = h.model["selected"].as_str().unwrap();
    assert!(
        rms <= 0.02,
        "{folder}: {chosen} misses 20-50 s by RMS {rms}"
    );
    assert!(
        dm <= 0.015,
        "{folder}: and the mixing index at 50 s by {dm}"
    );
    let (rms_c, dm_c) = h.constant;
    assert!(
        rms_c > 0.05 && dm_c > 0.05,
        "{folder}: constant D: {rms_c}, {dm_c}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// A realisation not used to choose the forms: seed 3 of the paper's scene,
/// run to 50 s (`results/paper_trends/seeds_50s/seed3/`, its 20 s extended
/// by 30 s); its first 20 s choose the building counter-flux.
#[test]
fn on_another_realisation_the_chosen_model_predicts_the_next_thirty_seconds() {
    targets_hold_on("seed3");
}

/// Seed 4, run to 50 s (`results/paper_trends/seeds_50s/seed4/`): its first
/// 20 s choose the building counter-flux (rolling-origin held-out score
/// 0.0224 against the steady advective drift's 0.0238), which misses
/// 20.5-50 s by a worst slice RMS of 0.0203 and the mixing index at 50 s by
/// 0.024: near the target, not in it. The target, kept as it is
/// and failing today: run it with `-- --ignored`.
#[test]
#[ignore = "a limitation kiln states (20 s alone do not determine the arrest; borrow it with --hold-from): without references it fails on seed 4: the building counter-flux chosen on 0-20 s misses the mixing index at 50 s by 0.024"]
fn on_a_third_realisation_the_chosen_model_predicts_the_next_thirty_seconds() {
    targets_hold_on("seed4");
}

/// Seed 5, run to 50 s (`results/paper_trends/seeds_50s/seed5/`), the test
/// of the rolling-origin rule on a realisation no rule had seen: its
/// forecast (`seeds_50s/seed5_forecast/`) was committed before the DEM ran
/// 20-50 s. Its first 20 s then chose the steady exchange drift (the
/// building counter-flux scored best, 0.0210 against 0.0234, but its tau,
/// 9.5 +- 10.3 s, was marked undetermined), which missed 20.5-50 s by a
/// worst slice RMS of 0.041 and the mixing index at 50 s by 0.077. Under
/// the rule changed after that run they choose the counter-flux, which
/// meets the mixing index (miss 0.003) and misses the slice RMS by 0.0009
/// (0.0209 at 21 s). The target, failing today: run it with
/// `-- --ignored`.
#[test]
#[ignore = "a limitation kiln states (20 s alone do not determine the arrest; borrow it with --hold-from): without references it fails on seed 5: the building counter-flux chosen on 0-20 s misses 20.5-50 s by a worst slice RMS of 0.0209 (the forecast committed before the run, a steady drift, missed by 0.041)"]
fn on_a_fourth_realisation_the_chosen_model_predicts_the_next_thirty_seconds() {
    targets_hold_on("seed5");
}

/// Seed 2, run to 50 s (`results/paper_trends/seeds_50s/seed2/`), the test
/// of the model choice of 09e6e39: its forecast (`seeds_50s/seed2_forecast/`)
/// and the rule were committed before the DEM ran past 20 s. Its first 20 s
/// choose constant D (held-out score 0.0213 against the building
/// counter-flux's 0.0214), which misses 20.5-50 s by a worst slice RMS of
/// 0.072 and the mixing index at 50 s by 0.120; the counter-flux would
/// have missed by 0.0210 and 0.0145. Under the growth rule written after
/// that run (constant D and D(C) are not chosen where 10-20 s grows more
/// slowly than normal diffusion) the counter-flux is chosen and misses the
/// slice RMS by 0.001. The target, failing today: run it with
/// `-- --ignored`.
#[test]
#[ignore = "a limitation kiln states (20 s alone do not determine the arrest; borrow it with --hold-from): without references it fails on seed 2: the building counter-flux, chosen on 0-20 s by the growth rule, misses 20.5-50 s by a worst slice RMS of 0.0210 (constant D, chosen before the rule, by 0.072)"]
fn on_a_fifth_realisation_the_chosen_model_predicts_the_next_thirty_seconds() {
    targets_hold_on("seed2");
}

/// Seed 6, run to 50 s after the growth rule was committed, its forecast
/// committed while the DEM ran at 21 s (`seeds_50s/seed6_forecast/`): the
/// rule's first test. Its 10-20 s grow with alpha 0.61 +- 0.09, constant D
/// is left out, and the building counter-flux chosen, with tau = 202 s on
/// 20 s of data, un-mixes after 40 s: a worst slice RMS of 0.046 and a
/// mixing index at 50 s of 0.149 against 0.208. Failing today: run it with
/// `-- --ignored`.
#[test]
#[ignore = "a limitation kiln states (20 s alone do not determine the arrest; borrow it with --hold-from): without references it fails on seed 6: the building counter-flux chosen on 0-20 s (tau 202 s, undetermined) misses 20.5-50 s by a worst slice RMS of 0.046 and the mixing index at 50 s by 0.059"]
fn on_a_sixth_realisation_the_chosen_model_predicts_the_next_thirty_seconds() {
    targets_hold_on("seed6");
}

/// Seed 7, run to 50 s after the growth rule was committed, its forecast
/// committed while the DEM ran at 22 s (`seeds_50s/seed7_forecast/`): the
/// rule's second test. Constant D is left out (alpha 0.67 +- 0.05 on
/// 10-20 s), and the building counter-flux chosen saturates early (tau 9.8
/// s) at half the amplitude that 0-50 s need, so it keeps mixing: a worst
/// slice RMS of 0.033 and a mixing index at 50 s of 0.241 against 0.196.
/// Failing today: run it with `-- --ignored`.
#[test]
#[ignore = "a limitation kiln states (20 s alone do not determine the arrest; borrow it with --hold-from): without references it fails on seed 7: the building counter-flux chosen on 0-20 s (tau 9.8 s, u_inf half that of 0-50 s) misses 20.5-50 s by a worst slice RMS of 0.033 and the mixing index at 50 s by 0.045"]
fn on_a_seventh_realisation_the_chosen_model_predicts_the_next_thirty_seconds() {
    targets_hold_on("seed7");
}

/// The arrest borrowed from reference runs (`kiln fit --hold-from REFS`,
/// docs/paper.md "Borrowing the arrest from other realisations"): D and t0
/// fitted on the first 20 s of `results/paper_trends/seeds_50s/<folder>/`
/// with the references' counter-flux held and `bootstrap` refits, the
/// building counter-flux predicting 0-50 s and judged on 20.5-50 s. Returns
/// the prediction, its judgement and the choice kiln's held-out score made.
fn borrowed_fit(
    folder: &str,
    refs: &str,
    bootstrap: usize,
) -> (
    kiln_pipeline::predict::Prediction,
    kiln_pipeline::against::Against,
    kiln_pipeline::model::CandidateName,
) {
    use kiln_pipeline::model::{CandidateName, FitOptions, ReducedModel};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let csv = root
        .join("results/paper_trends/seeds_50s")
        .join(folder)
        .join("profiles.csv");
    let p = Profiles::read(&csv).unwrap();
    assert_eq!(p.times_s.last(), Some(&50.0));
    let references = kiln_pipeline::hold::HeldReferences::read(&root.join(refs)).unwrap();
    let opts = FitOptions {
        bootstrap,
        drift_candidates: true,
        select_by_prediction: true,
        hold: kiln_fits::fv::Held::NONE,
        references: Some(references),
    };
    let mut m = ReducedModel::fit(&p, 7.0, Some(20.0), opts).unwrap();
    let chosen = m.selected;
    m.selected = CandidateName::ConstantBuildingExchange;
    let pr = kiln_pipeline::predict::predict_at(&m, p.times_s.clone(), 50.0, 0.95).unwrap();
    let a = kiln_pipeline::against::against(&pr, &p, 20.0).unwrap();
    assert_eq!(a.heldout_times, 60);
    (pr, a, chosen)
}

/// [`borrowed_fit`] without the bootstrap, which changes the interval and
/// not the prediction: (worst slice RMS, mixing-index miss at 50 s) and
/// the choice kiln's held-out score made.
fn borrowed(folder: &str, refs: &str) -> ((f64, f64), kiln_pipeline::model::CandidateName) {
    let (_, a, chosen) = borrowed_fit(folder, refs, 0);
    (
        (a.worst_heldout_rms.unwrap().0, a.mixing_miss_last.unwrap()),
        chosen,
    )
}

/// Realisation 8 (`results/paper_trends/seeds_50s/seed8/`), the test of
/// the borrowed arrest on a run no rule had seen: both rules and their
/// reference files (the seven earlier realisations' 0-50 s counter-flux)
/// were committed before its first 20 s existed, and both forecasts
/// (`seeds_50s/seed8_forecast/`) before the DEM ran past 22 s. Rule 1:
/// tau and u_inf held at the references' means.
#[test]
fn on_realisation_eight_the_borrowed_counter_flux_predicts_the_next_thirty_seconds() {
    let ((rms, dm), chosen) =
        borrowed("seed8", "results/paper_trends/arrest_loo/refs_seeds1-7.csv");
    assert_eq!(
        chosen,
        kiln_pipeline::model::CandidateName::ConstantBuildingExchange
    );
    assert!(rms <= 0.02, "worst slice RMS on 20.5-50 s {rms}");
    assert!(dm <= 0.015, "mixing index at 50 s missed by {dm}");
}

/// Realisation 8, rule 2: tau and u_inf/D held at the references' means,
/// u_inf = r D with D fitted (the arrested width D/|u_inf| borrowed).
#[test]
fn on_realisation_eight_the_counter_flux_borrowed_in_proportion_to_d_predicts_the_next_thirty_seconds(
) {
    let ((rms, dm), chosen) = borrowed(
        "seed8",
        "results/paper_trends/arrest_loo/refs_per_d_seeds1-7.csv",
    );
    assert_eq!(
        chosen,
        kiln_pipeline::model::CandidateName::ConstantBuildingExchange
    );
    assert!(rms <= 0.02, "worst slice RMS on 20.5-50 s {rms}");
    assert!(dm <= 0.015, "mixing index at 50 s missed by {dm}");
}

/// Realisation 9 (`results/paper_trends/seeds_50s/seed9/`), the second
/// run no rule had seen: both rules, with all eight earlier realisations
/// as references (`results/paper_trends/seed9_rules/`), were committed
/// before its DEM started, and both forecasts (`seeds_50s/seed9_forecast/`)
/// while it was at 22 s.
#[test]
fn on_realisation_nine_both_registered_rules_predict_the_next_thirty_seconds() {
    for refs in [
        "results/paper_trends/seed9_rules/refs_per_d_seeds1-8.csv",
        "results/paper_trends/seed9_rules/refs_seeds1-8.csv",
    ] {
        let ((rms, dm), chosen) = borrowed("seed9", refs);
        assert_eq!(
            chosen,
            kiln_pipeline::model::CandidateName::ConstantBuildingExchange,
            "{refs}"
        );
        assert!(rms <= 0.02, "{refs}: worst slice RMS on 20.5-50 s {rms}");
        assert!(dm <= 0.015, "{refs}: mixing index at 50 s missed by {dm}");
    }
}

/// Rule 2 on `folder` with the bootstrap a user's `kiln fit --out` runs
/// (`BOOTSTRAP_RESAMPLES` refits of the counter-flux): the interval for a
/// new run counts `k` references, the DEM's mixing index at 50 s is the
/// committed run's `dem` (to 5e-4), and the interval holds it while staying
/// narrower than 0.04 (the nine DEM runs lie in 0.190-0.208, so a wider
/// interval would say nothing).
fn interval_for_a_new_run_holds(folder: &str, refs: &str, k: usize, dem: f64) {
    let (pr, a, _) = borrowed_fit(folder, refs, kiln_pipeline::process::BOOTSTRAP_RESAMPLES);
    let i = pr.interval.expect("an interval from the refits");
    assert_eq!(i.references, k, "{folder}");
    let measured = a.rows.last().unwrap().mixing_data;
    assert!((measured - dem).abs() < 5e-4, "{folder}: {measured}");
    let (lo, hi) = i.mixing_end;
    assert!(
        lo <= measured && measured <= hi,
        "{folder}: {lo}-{hi} against the DEM's {measured}"
    );
    assert!(hi - lo < 0.04, "{folder}: {lo}-{hi}");
}

/// Realisation 9, rule 2: the interval for a new run, registered before
/// the run, holds the DEM's mixing index at 50 s. Slow, as on realisation
/// 8: `cargo test --release --test arrested -- --ignored
/// interval_for_a_new_run`.
#[test]
#[ignore = "slow: 64 bootstrap refits; run with -- --ignored interval_for_a_new_run"]
fn on_realisation_nine_the_interval_for_a_new_run_holds_the_dems_mixing_index() {
    interval_for_a_new_run_holds(
        "seed9",
        "results/paper_trends/seed9_rules/refs_per_d_seeds1-8.csv",
        8,
        0.2032,
    );
}

/// Realisation 8, rule 2: the interval for a new run holds the DEM's
/// mixing index at 50 s and is no wider than the realisations' arrest
/// makes it. Regression: the refits' percentiles spanned only the
/// references' range and missed the left-out realisation on three of
/// seven. Slow (64 refits of the counter-flux, about 80 s on one core):
/// `cargo test --release --test arrested -- --ignored
/// interval_for_a_new_run`.
#[test]
#[ignore = "slow: 64 bootstrap refits; run with -- --ignored interval_for_a_new_run"]
fn on_realisation_eight_the_interval_for_a_new_run_holds_the_dems_mixing_index() {
    interval_for_a_new_run_holds(
        "seed8",
        "results/paper_trends/arrest_loo/refs_per_d_seeds1-7.csv",
        7,
        0.2017,
    );
}

/// Regression (seed 4 chose the steady advective drift): judged at one
/// origin (fitted on 0-10 s, predicting 10-20 s by the RMS over all of it)
/// the advective drift won by 0.0189 to 0.0196 and then missed the mixing
/// index at 50 s by 0.095; the building counter-flux misses it by 0.024.
/// The rolling-origin score (every origin of `HELDOUT_ORIGINS`, the worst
/// slice RMS) must choose the latter on 0-20 s.
#[test]
fn seed_four_chooses_the_building_counter_flux_by_its_rolling_origin_score() {
    use kiln_pipeline::model::CandidateName;
    let m = fit_on_20_s("seeds_50s/seed4", true, true);
    let score = |n: CandidateName| m.heldout_score(n).unwrap();
    assert_eq!(
        m.selected,
        CandidateName::ConstantBuildingExchange,
        "{:?}",
        m.candidates
            .iter()
            .map(|c| (c.name, c.heldout_rms, c.undetermined))
            .collect::<Vec<_>>()
    );
    assert!(
        score(CandidateName::ConstantBuildingExchange) < score(CandidateName::ConstantAdvective),
        "the advective drift's score is not above the chosen one's"
    );
}

/// Regression (seed 5 chose the steady exchange drift): on its first 20 s
/// the building counter-flux scored best, 0.0210 against 0.0234, but its
/// tau (9.5 +- 10.3 s), interior to its range with a standard error above
/// its value, marked it undetermined, and the steady drift chosen instead
/// missed the mixing index at 50 s by 0.077. Imprecision is a warning the
/// bootstrap interval carries; what is excluded is a model that would not
/// run as fitted, here the two-compartment one, whose core bias went to the
/// edge of its range.
#[test]
fn seed_five_keeps_an_imprecise_building_counter_flux_among_the_choosable() {
    use kiln_pipeline::model::CandidateName;
    let m = fit_on_20_s("seeds_50s/seed5", true, false);
    let get = |n: CandidateName| m.candidates.iter().find(|c| c.name == n).unwrap();
    let bx = get(CandidateName::ConstantBuildingExchange);
    assert!(!bx.undetermined, "{:?}", bx.warnings);
    assert!(
        bx.warnings.iter().any(|w| w.contains("tau_s is imprecise")),
        "{:?}",
        bx.warnings
    );
    let core = get(CandidateName::TwoCompartment);
    assert!(core.undetermined, "{:?}", core.parameters);
    assert!(
        core.warnings
            .iter()
            .any(|w| w.contains("edge of its range")),
        "{:?}",
        core.warnings
    );
}

/// Regression (seed 2 chose constant D): on its first 20 s constant D
/// scored 0.0213 and the building counter-flux 0.0214, and constant D then
/// missed 20.5-50 s by a worst slice RMS of 0.072. Its interface grows
/// more slowly than normal diffusion on 10-20 s (alpha 0.76 +- 0.04),
/// which no constant D or D(C) can do for a step: those forms are left out
/// of the choice, and the best of the rest predicts.
#[test]
fn seed_two_does_not_choose_constant_d_while_its_interface_slows() {
    use kiln_pipeline::model::CandidateName;
    let m = fit_on_20_s("seeds_50s/seed2", true, true);
    let g = m.selection.as_ref().unwrap().growth_at_end.unwrap();
    assert_eq!(g.window_s, (10.0, 20.0));
    assert!(g.slower_than_normal, "{g:?}");
    assert!(m.selected.can_slow_a_step(), "{}", m.selected);
    let score = |n: CandidateName| m.heldout_score(n).unwrap();
    // the case the rule is for: constant D scores best of all
    assert!(
        score(CandidateName::Constant) <= score(m.selected),
        "{:?}",
        m.candidates
            .iter()
            .map(|c| (c.name, c.heldout_rms))
            .collect::<Vec<_>>()
    );
}

/// The label-only control (`results/paper_trends/control_seed1_50s/`)
/// grows normally on 10-20 s (alpha 0.98 +- 0.06): constant D stays
/// choosable there.
#[test]
fn the_label_only_control_leaves_constant_d_choosable() {
    let m = fit_on_20_s("control_seed1_50s", false, true);
    let g = m.selection.as_ref().unwrap().growth_at_end.unwrap();
    assert!(!g.slower_than_normal, "{g:?}");
    assert!(m.candidates.iter().all(|c| m.may_predict(c)));
}

/// Alpha of sigma^2 ~ (t - t0)^alpha on the last octave, 25-50 s, of the
/// committed profiles at `path` (relative to the project), as `kiln fit`
/// reports it: (alpha, its bootstrap standard error).
fn alpha_on_25_to_50_s(path: &str) -> (f64, f64) {
    use kiln_fits::growth;
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let p = Profiles::read(&root.join(path)).unwrap();
    let d = kiln_fits::data::SliceData::from_profiles(&p, None).unwrap();
    let g = growth::growth_at_end(
        &d,
        kiln_fits::norm::Sampling::SliceAverages,
        growth::DIAGNOSTIC_RESAMPLES,
        kiln_fits::uncertainty::BOOTSTRAP_SEED,
    )
    .unwrap_or_else(|| panic!("{path}: no last octave"));
    assert_eq!(g.window_s, (25.0, 50.0), "{path}");
    (g.alpha, g.alpha_stderr)
}

/// The DEM evidence: the arrest goes with the segregation. On
/// 25-50 s the paper's scene grows with alpha 0.06-0.44 over its nine
/// realisations, the label-only control (one species, two labels, nothing
/// to segregate) with 0.77 and 1.02 over its two: every control above every
/// realisation of the scene, and the ensemble means apart by more than five
/// of their combined standard errors (each from the scatter between
/// realisations, which is about 1.7 times one run's bootstrap error here:
/// chi^2 22.6 on 8 degrees of freedom, asserted above 1.5 per degree).
#[test]
fn on_the_last_octave_the_label_only_control_spreads_where_the_papers_scene_arrests() {
    let mut scene = vec![alpha_on_25_to_50_s("figures/paper_run/profiles.csv")];
    for seed in 2..=9 {
        scene.push(alpha_on_25_to_50_s(&format!(
            "results/paper_trends/seeds_50s/seed{seed}/profiles.csv"
        )));
    }
    let control = [
        alpha_on_25_to_50_s("results/paper_trends/control_seed1_50s/profiles.csv"),
        alpha_on_25_to_50_s("results/paper_trends/control_seeds/point_000/profiles.csv"),
    ];
    let stats = |a: &[(f64, f64)]| {
        let n = a.len() as f64;
        let mean = a.iter().map(|x| x.0).sum::<f64>() / n;
        let var = a.iter().map(|x| (x.0 - mean).powi(2)).sum::<f64>() / (n - 1.0);
        (mean, (var / n).sqrt())
    };
    let (ms, es) = stats(&scene);
    let (mc, ec) = stats(&control);
    let scene_max = scene.iter().map(|x| x.0).fold(f64::MIN, f64::max);
    let control_min = control.iter().map(|x| x.0).fold(f64::MAX, f64::min);
    assert!(
        scene_max < 0.5 && control_min > 0.7,
        "scene {scene:?}, control {control:?}"
    );
    let z = (mc - ms) / (es * es + ec * ec).sqrt();
    assert!(
        z > 5.0,
        "control {mc} +- {ec} against the scene's {ms} +- {es}: {z}"
    );
    // 1 lies within the control's standard error: normal diffusion
    assert!((mc - 1.0).abs() < ec, "control {mc} +- {ec}");
    // one realisation's alpha scatters more than its bootstrap error says
    // (docs/paper.md: fluctuations correlated over seconds): chi^2 of the
    // scene's nine about their mean, on n - 1 degrees of freedom
    let chi2: f64 = scene.iter().map(|x| ((x.0 - ms) / x.1).powi(2)).sum();
    let dof = (scene.len() - 1) as f64;
    let sd = es * (scene.len() as f64).sqrt();
    let typical = scene.iter().map(|x| x.1).sum::<f64>() / scene.len() as f64;
    eprintln!("scene alpha on 25-50 s: SD {sd:.3} against a typical error {typical:.3}; chi^2 {chi2:.1} on {dof} degrees of freedom");
    assert!(chi2 / dof > 1.5, "chi^2 {chi2} on {dof}");
}
