//! Progress bars on stderr (indicatif), hidden with `--quiet` or off a
//! terminal.

use std::io::IsTerminal;

/// A progress bar on stderr (hidden when quiet or not on a terminal).
pub fn progress_bar(quiet: bool) -> Box<dyn FnMut(&kiln_dem::Progress)> {
    if quiet || !std::io::stderr().is_terminal() {
        return Box::new(|_| {});
    }
    let bar = indicatif::ProgressBar::new(1000);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {msg} ETA {eta}").expect("template"),
    );
    Box::new(move |p: &kiln_dem::Progress| {
        let total = p.settle_s + p.duration_s;
        let done = (p.t_s + p.settle_s) / total.max(1e-300);
        bar.set_position((1000.0 * done).clamp(0.0, 1000.0) as u64);
        bar.set_message(format!(
            "t = {:7.3} s of {:.2} s{}  {:.2e} particle-steps/s",
            p.t_s,
            p.duration_s,
            if p.t_s < 0.0 { " (settling)" } else { "" },
            p.particle_steps_per_s
        ));
        if done >= 1.0 {
            bar.finish_and_clear();
        }
    })
}

/// A bar of points done with an ETA (hidden when quiet or not on a terminal).
pub fn points_bar(quiet: bool, points: usize) -> indicatif::ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(points as u64);
    b.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} points  ETA {eta}")
            .expect("template"),
    );
    b
}
