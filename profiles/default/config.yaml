# Local runs (picked up automatically: snakemake looks for profiles/default/).
# No `cores:` here: `snakemake --cores all` (or N) says how much of the machine to use.
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
keep-going: false
# The greedy scheduler: Snakemake's default ILP solver re-plans at every job end and took ~55 s
# of CPU on one of the two cores during a cold default run (8 min 24 s); greedy took 7 min 38 s
# (benchmarks/pipeline_timing.py, 2026-12-21; config/README.md). The rules set no
# priorities or shared resources that an ILP plan would weigh.
scheduler: greedy
