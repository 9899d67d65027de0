#!/bin/sh
# The paper's open question (docs/design-study.md): which passive secondary suspension, front
# and rear stiffness and damping, gives the least worst ISO 2631-1 a_w over 10 to 30 m/s on the
# german_low guideway of scenarios/odu_irregular.toml, with the smallest gap at least 6 mm?
# Run from the repository root: `sh examples/design_study.sh` (about 20 s and 40 s on two
# cores); writes out/design-study-nm/ and out/design-study-pso/.
set -e
MAGLEV=${MAGLEV:-maglev}
study() {
    "$MAGLEV" optimize --scenario scenarios/odu_irregular.toml \
        --param 'vehicle.springs[0].stiffness+vehicle.springs[1].stiffness=1.0e6:5.0e6:log' \
        --param 'vehicle.springs[2].stiffness+vehicle.springs[3].stiffness=0.7e6:3.5e6:log' \
        --param 'vehicle.springs[0].damping_ratio+vehicle.springs[1].damping_ratio=0.01:1:log' \
        --param 'vehicle.springs[2].damping_ratio+vehicle.springs[3].damping_ratio=0.01:1:log' \
        --objective ride.weighted_rms_wk --constraint 'min_gap>=0.006' \
        --case motion.speed=10:30:5 --force "$@"
}
study --method nelder-mead --budget 150 --out out/design-study-nm
study --method particle-swarm --budget 300 --seed 1 --out out/design-study-pso
# The paper's springs against the swarm's best, 10 to 30 m/s in 2.5 m/s steps: the a_w, gap and
# peak-acceleration plots of out/design-study-compare/plots/ have one line for each.
"$MAGLEV" sweep --scenario scenarios/odu_irregular.toml --force --out out/design-study-compare \
    --vary motion.speed=10:30:2.5 \
    --vary 'vehicle.springs[0].stiffness=2.353e6,1.0e6; vehicle.springs[1].stiffness=2.359e6,1.0e6;
            vehicle.springs[2].stiffness=1.637e6,0.7e6; vehicle.springs[3].stiffness=1.629e6,0.7e6;
            vehicle.springs[0].damping_ratio=0.025,0.473; vehicle.springs[1].damping_ratio=0.025,0.473;
            vehicle.springs[2].damping_ratio=0.025,0.673; vehicle.springs[3].damping_ratio=0.025,0.673'
