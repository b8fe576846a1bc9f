//! How a front run ended: what its outputs and the command's report are made from.

use std::path::PathBuf;

use super::checkpoint::Member;

/// How a run ended.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Run directory.
    pub dir: PathBuf,
    /// Whether Ctrl-C stopped it before its budget was spent.
    pub interrupted: bool,
    /// Evaluations and generations done.
    pub evaluations: u64,
    pub generations: u64,
    /// The archive's members at the end, before the re-simulation check.
    pub archive: Vec<Member>,
    /// Wall time of this process's part \[s\] and over all sessions \[s\].
    pub wall_s: f64,
    pub total_s: f64,
    /// The reported front's size and hypervolume [m·J], and how many archive designs its
    /// re-simulation check left out.
    pub front_size: usize,
    pub hypervolume: f64,
    pub dropped: usize,
    /// The energy of the second objective (the hypervolume's reference follows it).
    pub energy: crate::sim::cost::Energy,
}

impl Outcome {
    /// The run in a few lines, as `fivebar front` prints it.
    pub(crate) fn report(&self) -> String {
        let r = crate::codesign::objectives::reference_point(self.energy);
        format!(
            "{} after {} generations, {} evaluations, {:.1} s ({:.0} evaluations/s)\n\
             front: {} designs, hypervolume {:.2} m·J against ({} m, {} J){}\nresults in {}\n",
            if self.interrupted {
                "interrupted"
            } else {
                "finished"
            },
            self.generations,
            self.evaluations,
            self.wall_s,
            self.evaluations as f64 / self.total_s.max(1e-9),
            self.front_size,
            self.hypervolume,
            r[0],
            r[1],
            match self.dropped {
                0 => String::new(),
                1 => "; 1 archive design left out (its quarter-step re-simulation disagrees)"
                    .to_string(),
                n => format!(
                    "; {n} archive designs left out (their quarter-step re-simulation disagrees)"
                ),
            },
            self.dir.display()
        )
    }
}
