# The intended output changes of the library that names no flag (the outputs name configuration
# keys and placeholders, not flags); everything else is unchanged but the figures, which are
# clipped to their panels and rasterised from their SVG. Applied with sed -E to the earlier
# outputs by scripts/same-outputs compare.
# summary.md of front: the prose names the configuration keys instead of the flags.
s/passes the physics audit of `--physics ([a-z]+)` and its re-simulation/passes the physics audit of `\1` physics and its re-simulation/
s/(`designs\/<k>\.toml` reproduces row k) with the command in its header\./\1 with the line in its header./
s/Energies up to ([0-9.]+) J were searched \(`--max-energy`\)\./Energies up to \1 J were searched (`max_energy_j`)./
s/^\*\*Robust front\*\* \(`--robust ([0-9]+)`\): /**Robust front** (`robust_samples = \1`): /
# sweep.sbatch (sweep run --executor slurm): the header comment, one line in the file.
s/^(# fivebar sweep .+: one array task per sweep task, written by `fivebar sweep run)( --executor slurm`)\.$/\1` for Slurm./
# Help texts (-h and --help): placeholders in capitals.
s/\(default results\/<case>-<seed>, front-<case>-<seed> for a front, /(default results\/CASE-SEED, front-CASE-SEED for a front, /
s/\(default results\/robustness-<first design>-<seed>, numbered if taken\)/(default results\/robustness-DESIGN-SEED, DESIGN the first design's name, numbered if taken)/
s/Sweep directory \(default results\/sweeps\/<name>\)/Sweep directory (default results\/sweeps\/NAME)/
# Stage-1 cache (results/cache/actuator_table-SELECTION-VARIANT.json): the fingerprint changes
# because the hashed source list names registry.rs and brute_force.rs (were gearboxes.rs and
# search.rs); the file names and the tables are unchanged.
s/^\{"fingerprint":"4162f9b30477bf0b","selection":"reference","variant":"reference",/{"fingerprint":"4c13be555b8c5a33","selection":"reference","variant":"reference",/
s/^\{"fingerprint":"be1c4abf7047fdc4","selection":"reference","variant":"paper",/{"fingerprint":"2920da77ab66f63c","selection":"reference","variant":"paper",/
s/^\{"fingerprint":"51378094ee4c227a","selection":"min-cost","variant":"reference",/{"fingerprint":"58004ee4c4bfcaf2","selection":"min-cost","variant":"reference",/
s/^\{"fingerprint":"1dadc9ec6f358525","selection":"min-cost","variant":"paper",/{"fingerprint":"90a14562c13e16ad","selection":"min-cost","variant":"paper",/
