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

say "== Kinematic identification (Sec. 4.3, Figs. 14-15): as-built robot = Table 4, 1 mm camera noise"
# The simulated as-built robot is data/tarantula-identified.json (the paper's Table 4); the
# identification uses only the measured points, then compares with the CAD model.
ident="$out/ident"
mkdir -p "$ident"
for l in 1 2 3 4; do
  tarantula synth --model data/tarantula-identified.json --leg leg$l --sigma-m 0.001 --seed $l --out-dir "$ident"
  for j in theta1 b2 theta3 theta4; do
    tarantula fit-joint "$ident/leg$l.$j.csv" -o "$ident/leg$l.$j.json" --quiet
  done
  tarantula extract-dh "$ident"/leg$l.{theta1,b2,theta3,theta4}.json --tool "$ident/leg$l.tool.csv" \
    --home "$ident/leg$l.home.csv" --name leg$l --nominal "$model" -o "$ident/leg$l.json"
done
tarantula extract-dh --model "$ident"/leg{1,2,3,4}.json --nominal "$model" \
  --wheel-diff "$out/fig15-wheel-diff.csv" --report "$out/identification-report.json" -o "$out/tarantula-identified-from-sweeps.json"
printf 'x_m,y_m,z_m\n-0.7038,-1.8386,0.1208\n-0.8728,-1.8400,0.1219\n-0.8693,-2.1265,0.1205\n-0.6994,-2.1242,0.1205\n' > "$ident/paper-J1-J4.csv"
tarantula extract-dh --trunk "$ident/paper-J1-J4.csv" -o "$out/trunk-paper-J1-J4.json"
fits=()
for l in 1 2 3 4; do for j in theta1 b2 theta3 theta4; do fits+=(--fit "$ident/leg$l.$j.csv,$ident/leg$l.$j.json"); done; done
tarantula plot joint-fit "${fits[@]}" --trunk-axes "$ident/leg1.theta1.json,$ident/leg2.theta1.json,$ident/leg3.theta1.json,$ident/leg4.theta1.json" \
  --plane 3d --title "Fig. 14: fitted joint axes of the four legs and the trunk rectangle" --out "$out/fig14-joint-fits.png"
tarantula plot fit-report "$ident"/leg1.{theta1,b2,theta3,theta4}.csv --sigma-m 0.001 \
  --title "Identification report: leg 1's sweeps against 1 mm noise" --out "$out/identification-report-leg1.png"
tarantula plot comparison "$out/fig15-wheel-diff.csv" --title "Fig. 15: identified vs CAD wheel positions" --out "$out/fig15-identified-vs-cad.png"
# Identified DH next to the paper's Table 4, the truth of this simulation.
python3 - "$ident" > "$out/identified-dh-vs-table4.csv" <<'PY'
import json, sys
table4 = {1: (90.17, -91.13, 89.86, 485.23, 69.21), 2: (90.01, -91.07, 89.06, 480.13, 70.12),
          3: (89.71, -89.89, 90.32, 482.72, 72.35), 4: (89.96, -90.14, 89.78, 482.36, 78.16)}
print("leg,alpha1_deg,alpha2_deg,alpha3_deg,b2_offset_mm,table4_alpha1_deg,table4_alpha2_deg,table4_alpha3_deg,table4_b2_mm")
for l in range(1, 5):
    j = json.load(open(f"{sys.argv[1]}/leg{l}.json"))["joints"]
    a = [x["alpha_deg"] for x in j]
    print(f"leg{l},{a[0]:.2f},{a[1]:.2f},{a[2]:.2f},{j[1]['b_m'] * 1e3:.2f}," + ",".join(str(v) for v in table4[l][:4]))
PY

say "== Reconfiguration: quintic joint trajectory, legs and wheels"
tarantula quintic -j leg1.theta1_deg=0:90 -j leg1.b2_m=0:0.3 -j leg2.b2_m=0:0.3 -j leg3.b2_m=0:0.3 -j leg4.b2_m=0:0.3 \
  -j leg1.theta4_deg=0 -j leg2.theta4_deg=0 -j leg3.theta4_deg=0 -j leg4.theta4_deg=0 \
  --duration-s 4 --rate-hz 25 -o "$out/reconfigure-joints.csv"
tarantula fk -m "$model" --constrained --frames all "$out/reconfigure-joints.csv" -o "$out/reconfigure-frames.csv"
tarantula fk -m "$model" --constrained "$out/reconfigure-joints.csv" -o "$out/reconfigure-wheels.csv"
tarantula plot trajectory "$out/reconfigure-joints.csv" --out "$out/reconfigure-joints.png"
tarantula plot trajectory "$out/reconfigure-wheels.csv" --out "$out/reconfigure-wheels.png"
tarantula plot pose "$out/reconfigure-frames.csv" --out "$out/reconfigure-pose.png"

say "== A robot's log: ROS 2 bag -> joint table -> fk (and its frames back to MCAP) -> plots"
# The bag stands for a robot's recording: a committed one that Foxglove's mcap-ros2-support
# wrote (scripts/log_fixtures.py), copied as the log of this run.
cp tests/fixtures/log/zstd.mcap "$out/robot-log.mcap"
tarantula log info "$out/robot-log.mcap" --quiet > "$out/robot-log-info.txt"
tarantula log export "$out/robot-log.mcap" --topic /joint_states -m "$model" -o "$out/robot-log-joints.csv" --quiet
tarantula fk -m "$model" --frames all "$out/robot-log-joints.csv" -o "$out/robot-log-frames.csv" --mcap "$out/robot-log-fk.mcap"
tarantula plot trajectory "$out/robot-log-joints.csv" --only leg1. --out "$out/robot-log-joints.png"
tarantula plot pose "$out/robot-log-frames.csv" --out "$out/robot-log-pose.png"
tarantula log export "$out/robot-log.mcap" --topic /tf --parent odom --child camera --chain -o "$out/robot-log-camera.csv" --quiet

say "== Wheels: the trajectory test (4 m forward, steer 90 deg, 1 m) by odometry"
awk 'BEGIN { print "t_s,vx_m_s,vy_m_s,omega_deg_s";
             for (i = 0; i <= 100; i++) { t = i / 10; if (t < 8) print t ",0,0.5,0"; else print t ",0.5,0,0" } }' \
  > "$out/trajectory-test-twist.csv"
tarantula maneuverability analyze -m "$model" --theta1-deg 30 --b2-m 0.2 --icr-m 0,0 > "$out/maneuverability-spin.json"
tarantula maneuverability analyze -m "$model" --theta1-deg 30 --b2-m 0.2 --heading-deg 90 > "$out/maneuverability-forward.json"
tarantula maneuverability ik -m "$model" --theta1-deg 30 --b2-m 0.2 "$out/trajectory-test-twist.csv" -o "$out/trajectory-test-wheels.csv"
tarantula maneuverability odometry -m "$model" --theta1-deg 30 --b2-m 0.2 "$out/trajectory-test-wheels.csv" -o "$out/trajectory-test-odometry.csv"

tarantula plot wheels "$out/maneuverability-spin.json" --out "$out/wheels-spin.png"

say "== Marker map (Fig. 11): 60 rendered views of 20 markers on three boards -> map"
rm -rf "$out/map-views"
tarantula track render --camera data/map/camera.yml --map data/map/three-boards.json \
  --poses data/map/views.csv --output "$out/map-views" --quiet
tarantula track map "$out/map-views" --camera data/map/camera.yml -o "$out/marker-map.json" \
  --yaml "$out/marker-map.yml" --points "$out/marker-map-corners.csv" --quiet 2> "$out/marker-map.log" || { cat "$out/marker-map.log" >&2; exit 1; }
tarantula plot map "$out/marker-map.json" --title "Marker map built from 60 views, with the camera poses" --out "$out/marker-map.png"

say "== A camera's log: ROS 2 bag -> track poses (the camera from its CameraInfo) -> MCAP for Foxglove"
# A committed bag (scripts/camera_bag_fixtures.py: frames track render drew, written by
# mcap-ros2-support), copied as the recording of this run.
cp tests/fixtures/log/camera/cam.mcap "$out/camera-log.mcap"
tarantula track poses "$out/camera-log.mcap" --topic /camera/image_raw -c "$out/camera-log.mcap" \
  --map tests/fixtures/log/camera/map.json -o "$out/camera-log-poses.csv" --mcap "$out/camera-log-poses.mcap" --quiet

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

say "== The identified robot as URDF (for RViz or a simulator)"
tarantula model urdf "$out/tarantula-identified-from-sweeps.json" -o "$out/tarantula-identified.urdf"
check_urdf "$out/tarantula-identified.urdf" > "$out/tarantula-identified-check-urdf.txt"

say "== Stance planning (Fig. 2): the paper's drain and a street cross-section"
tarantula stance -m data/tarantula.json --drain-m 1.5,0.4,0.8 --psi-deg 10 \
  --row "$out/stance-drain-row.csv" -o "$out/stance-drain.json"
tarantula plot stance "$out/stance-drain.json" -m data/tarantula.json \
  --title "Fig. 2: stance in the 1.5 / 0.4 / 0.8 m drain, 10 deg pavements (most clearance)" --out "$out/fig2-stance-drain.png"
tarantula stance -m data/tarantula.json --profile data/profile-steps.csv --objective margin \
  --from "$out/stance-drain-row.csv" --trajectory "$out/stance-steps-reconfiguration.csv" -o "$out/stance-steps.json"
tarantula plot stance "$out/stance-steps.json" -m data/tarantula.json \
  --title "Stance across a kerb and a step (wheels farthest from the pavement ends)" --out "$out/stance-steps.png"

say ""
say "Summary"
grep -o '"verdict": "[^"]*"' "$out/workspace-summary.json" | sed 's/"verdict": /  drain: /'
awk -F'[:,]' '/"length_m"/ { l = $2 } /"breadth_m"/ { b = $2 } END { printf "  trunk from the paper'"'"'s J1..J4: %.5f x %.5f m (paper prints 0.2855 x 0.1696)\n", l, b }' "$out/trunk-paper-J1-J4.json"
say "  identified DH (from simulated sweeps of the Table 4 robot) vs Table 4:"
python3 -c "import csv, sys; rows = list(csv.reader(open(sys.argv[1]))); w = [max(map(len, c)) for c in zip(*rows)]; [print('    ' + '  '.join(f.ljust(n) for f, n in zip(r, w)).rstrip()) for r in rows]" "$out/identified-dh-vs-table4.csv"
awk -F'[:,]' '/"angle_deg"/ { printf "  trajectory test: measured turn %.2f deg (paper: 87.8)\n", $2 }' "$out/trajectory-test-path.json" | head -1
python3 -c "import json, sys; m = json.load(open(sys.argv[1])); print(f'  marker map: {len(m[\"markers\"])} markers, {m[\"rms_px\"]:.3f} px RMS reprojection, {len(m[\"issues\"])} issues reported (marker-map.log)')" "$out/marker-map.json"
say "Files in $out/:"
find "$out" -maxdepth 1 -type f | sort | sed 's/^/  /'
say "  $out/trajectory-test-frames/, $out/map-views/ (rendered camera frames)"
