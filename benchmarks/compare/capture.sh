#!/usr/bin/env bash
# capture.sh OUTDIR: the JSON of simulate, reproduce, fcr, data inspect, a short tune and pareto, and
# trace on the shared week, for comparing two commits (benchmarks/compare/compare.py A B).
# Run from a checkout; G="python benchmarks/compare/run_tree.py /path/to/checkout" picks the tree
# (PYTHONPATH alone does not: an editable install's finder comes first).
set -u
OUT=$1; mkdir -p $OUT
G="${G:-.venv/bin/govjax}"
W=${GOVJAX_SHARED:-../shared}/data/nordic_2015-01-01_to_07_statnett_1s.csv.gz
run() { name=$1; shift; /usr/bin/time -f "%e s" -o $OUT/$name.time $G "$@" --json --no-progress > $OUT/$name.json 2> $OUT/$name.err; echo "$name rc=$?" >> $OUT/rc.txt; }
run sim_default simulate --data $W
run sim_fdz simulate --data $W --kp 5 --ki 0.8333 --floating-dead-zone 0.0002 --tf 2
run sim_smooth_grad simulate --data $W --start "2015-01-02 00:00:00" --end "2015-01-02 06:00:00" --mode smooth --grad
run reproduce3 reproduce --table 3 --data $W
run reproduce4 reproduce --table 4 --data $W
run fcr_default fcr
run fcr_row4 fcr --kp 5 --ki 0.8333
run fcr_dup fcr --kp 5 --ki 2.083 --product fcr-d-up
run fcr_tables fcr --paper-tables
run inspect data inspect $W
run tune_short tune --data $W --start "2015-01-02 00:00:00" --end "2015-01-02 12:00:00" --max-freq-std default --iterations 4 --proxy-days 0.25
run pareto_short pareto --data $W --start "2015-01-02 00:00:00" --end "2015-01-02 06:00:00" --points 3 --iterations 3 --proxy-days 0.25
run trace trace --data $W --at 36000 --duration 600 --kp 5
