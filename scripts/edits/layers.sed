# The intended output changes of the refactor into layers; everything else is unchanged.
# summary.md of optimize: λ2 = 1 − λ1 printed as a reader writes it (0.45, not
# 0.44999999999999996).
s/ \+ 0\.44999999999999996·E;/ + 0.45·E;/
s/ \+ 0\.09999999999999998·E;/ + 0.1·E;/
s/ \+ 0\.010000000000000009·E;/ + 0.01·E;/
# summary.md of robustness: a | inside a table cell is escaped.
/^\| design \| (unperturbed|against) /s/([^\\])\|X\|/\1\\|X\\|/g
# models/gearbox.toml (an input the scenarios copy): K_g lives next to each gearbox type.
/^k_ratio_sspg = 10\.0 /c\
# K_g is each gearbox type's own (src/actuators/sspg.rs, cpg.rs, wpg.rs: 10, 10 and 1 in the\
# reference code; the paper: 1 for every type).
/^k_ratio_(cpg|wpg) = /d
# stderr of a resume of a finished run: the run layer's message names no flag.
s/\(start a new run with --out\)/(start a new run in another directory)/
