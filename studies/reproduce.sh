#!/usr/bin/env bash
# The reproduction of Zenit (2005), Figures 3 and 4, in resumable steps: run it again after a
# kill or a reboot and it goes on where it stopped (finished members are skipped).
#   nohup studies/reproduce.sh > sweep_runs/reproduce.log 2>&1 &
# Then docs/reproduction/ is refreshed from what has finished with
#   studies/reproduce.sh --results
set -uo pipefail
cd "$(dirname "$0")/.."
sweeps=(configs/zenit2005/sweep_n600.toml configs/zenit2005/sweep.toml
        configs/zenit2005/sweep_restitution.toml configs/zenit2005/sweep_stiffness.toml
        configs/zenit2005/sweep_wide.toml)
if [[ "${1:-}" == "--results" ]]; then
    for s in "${sweeps[@]}"; do granucol sweep "$s" --results-only; done
    granucol sweep configs/zenit2005/sweep.toml --quick --results-only
    granucol sweep configs/zenit2005/sweep_restitution.toml --quick --results-only
    # what docs/reproduction.md reports: the paper's sweep in docs/reproduction/, each other
    # sweep that has results in a folder of its own
    for d in zenit2005 zenit2005_n600 zenit2005_restitution zenit2005_kU7.99e5 zenit2005_R36 zenit2005_quick zenit2005_restitution_quick; do
        src=sweep_runs/$d
        [[ -f $src/results.csv && $(wc -l < "$src"/results.csv) -gt 1 ]] || continue
        dst=docs/reproduction; [[ $d == zenit2005 ]] || dst=docs/reproduction/${d#zenit2005_}
        mkdir -p "$dst"
        cp "$src"/results.csv "$src"/results.json "$dst"/
        sed -i "s#$PWD/##g" "$dst"/results.json   # member paths relative to the repository
        cp "$src"/fig3_height.png "$src"/fig3_height.pdf "$src"/fig4_spread.png "$src"/fig4_spread.pdf "$dst"/ 2>/dev/null || true
    done
    exit 0
fi
for s in "${sweeps[@]}"; do
    echo "== $(date '+%F %T') granucol sweep $s"
    granucol sweep "$s" || echo "== $s: some members failed (see the .failed files); going on"
done
echo "== $(date '+%F %T') all sweeps done"
