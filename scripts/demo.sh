#!/usr/bin/env bash
# The toolkit's main job on the shipped data: the paper's figures and tables regenerated
# under out/. Sets up (installs and builds) first if needed.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
export PATH="$PWD/target/release:$PATH"
out=out
mkdir -p "$out"
model=data/tarantula.json
say() { printf '%s\n' "$*"; }

say "== Workspace (Fig. 9)"
tarantula workspace -m "$model" --legs leg1 --steps 25 --fix leg1.theta4_deg=0 -o "$out/workspace-leg1.csv" --quiet
tarantula plot workspace "$out/workspace-leg1.csv" --color theta1_deg --title "Fig. 9a: workspace of one leg (frontal plane)" --out "$out/fig9a-workspace-leg.png"
tarantula workspace -m "$model" --constrained --psi-deg 10 --samples 200000 --seed 7 --drain-m 1.5,0.4,0.8 \
  --summary "$out/workspace-summary.json" -o "$out/workspace-robot.csv" --quiet
tarantula plot workspace "$out/workspace-robot.csv" --drain-m 1.5,0.4,0.8 --psi-deg 10 \
  --title "Fig. 9b: four legs under Eq. 4/5, psi = 10 deg, drain W 1.5 w 0.4 h 0.8 m" --out "$out/fig9b-workspace-robot.png"

say "== Reconfiguration: quintic joint trajectory, legs and wheels"
tarantula quintic -j leg1.theta1_deg=0:90 -j leg1.b2_m=0:0.3 -j leg2.b2_m=0:0.3 -j leg3.b2_m=0:0.3 -j leg4.b2_m=0:0.3 \
  -j leg1.theta4_deg=0 -j leg2.theta4_deg=0 -j leg3.theta4_deg=0 -j leg4.theta4_deg=0 \
  --duration-s 4 --rate-hz 25 -o "$out/reconfigure-joints.csv"
tarantula fk -m "$model" --constrained --frames all "$out/reconfigure-joints.csv" -o "$out/reconfigure-frames.csv"
tarantula fk -m "$model" --constrained "$out/reconfigure-joints.csv" -o "$out/reconfigure-wheels.csv"
tarantula plot trajectory "$out/reconfigure-joints.csv" --out "$out/reconfigure-joints.png"
tarantula plot trajectory "$out/reconfigure-wheels.csv" --out "$out/reconfigure-wheels.png"
tarantula plot pose "$out/reconfigure-frames.csv" --out "$out/reconfigure-pose.png"

say "== Wheels: the trajectory test (4 m forward, steer 90 deg, 1 m) by odometry"
awk 'BEGIN { print "t_s,vx_m_s,vy_m_s,omega_deg_s";
             for (i = 0; i <= 100; i++) { t = i / 10; if (t < 8) print t ",0,0.5,0"; else print t ",0.5,0,0" } }' \
  > "$out/trajectory-test-twist.csv"
tarantula maneuverability analyze -m "$model" --theta1-deg 30 --b2-m 0.2 --icr-m 0,0 > "$out/maneuverability-spin.json"
tarantula maneuverability analyze -m "$model" --theta1-deg 30 --b2-m 0.2 --heading-deg 90 > "$out/maneuverability-forward.json"
tarantula maneuverability ik -m "$model" --theta1-deg 30 --b2-m 0.2 "$out/trajectory-test-twist.csv" -o "$out/trajectory-test-wheels.csv"
tarantula maneuverability odometry -m "$model" --theta1-deg 30 --b2-m 0.2 "$out/trajectory-test-wheels.csv" -o "$out/trajectory-test-odometry.csv"

tarantula plot wheels "$out/maneuverability-spin.json" --out "$out/wheels-spin.png"

say "== Trajectory test tracked by the camera (Fig. 16): render, track, measure"
# The camera sits in the trunk 0.3 m above the ground looking forward at a wall of 24
# ARUCO_MIP_36H12 markers 6 m ahead; its poses follow the odometry path.
awk -F, 'NR == 1 { print "t_s,x_m,y_m,z_m,qw,qx,qy,qz"; next }
  { h = $4 * 3.14159265358979 / 360; c = 0.7071067811865476;
    printf "%s,%s,%s,0.3,%.17g,%.17g,%.17g,%.17g\n", $1, $2, $3, cos(h) * c, -cos(h) * c, -sin(h) * c, sin(h) * c }' \
  "$out/trajectory-test-odometry.csv" > "$out/trajectory-test-camera-truth.csv"
rm -rf "$out/trajectory-test-frames"
tarantula track render --camera data/paper_camera.yml --map data/trajectory-test/wall.json \
  --poses "$out/trajectory-test-camera-truth.csv" --output "$out/trajectory-test-frames" --margin-cells 2 --quiet
tarantula track poses "$out/trajectory-test-frames" --camera data/paper_camera.yml --map data/trajectory-test/wall.json \
  --fps 10 --extrinsic data/trajectory-test/camera-in-robot.json -o "$out/trajectory-test-tracked.csv" --quiet
tarantula track path "$out/trajectory-test-tracked.csv" --reference-m 4,1 --reference-angles-deg 90 \
  --segments "$out/trajectory-test-segments.csv" -o "$out/trajectory-test-path.json"
tarantula plot path "$out/trajectory-test-tracked.csv" "$out/trajectory-test-odometry.csv" --labels tracked,odometry \
  --segments "$out/trajectory-test-segments.csv" --title "Fig. 16: 4 m forward, steer 90 deg, 1 m (tracked vs odometry)" \
  --out "$out/fig16-trajectory-test.png"

say ""
say "Summary"
grep -o '"verdict": "[^"]*"' "$out/workspace-summary.json" | sed 's/"verdict": /  drain: /'
awk -F'[:,]' '/"angle_deg"/ { printf "  trajectory test: measured turn %.2f deg (paper: 87.8)\n", $2 }' "$out/trajectory-test-path.json" | head -1
say "Files in $out/:"
find "$out" -maxdepth 1 -type f | sort | sed 's/^/  /'
say "  $out/trajectory-test-frames/ (rendered camera frames)"
