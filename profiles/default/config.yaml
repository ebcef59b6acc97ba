# Local runs (picked up automatically: snakemake looks for profiles/default/).
# No `cores:` here: `snakemake --cores all` (or N) says how much of the machine to use.
printshellcmds: true
show-failed-logs: true
rerun-incomplete: true
keep-going: false
