#!/usr/bin/env bash
# Inside the with_vcan.sh VM: vcan0 up, the runtime images in place, writable HOME/TMPDIR/ROS_LOG_DIR,
# then the command (bounded by its timeout); its exit code goes to OUT/exit_code for the host.
#   bash scripts/vcan/guest.sh OUT      (OUT: env.sh, cmd.sh, timeout_s, images written by with_vcan.sh)
set -uo pipefail
out="${1:?usage: guest.sh OUT_DIR}"
say() { printf 'with_vcan[vm]: %s\n' "$*" >&2; }
fail() { say "ERROR: $*"; echo 125 > "$out/exit_code"; exit 125; }
export PATH="/usr/sbin:/sbin:/usr/bin:/bin:$PATH"

modprobe vcan && modprobe can_raw || fail "modprobe vcan/can_raw failed (kernel $(uname -r))"
ip link add dev vcan0 type vcan && ip link set up vcan0 || fail "cannot create vcan0"
say "vcan0 up on $(uname -r), $(nproc) CPUs"

# Read-only ext4 images of the Python runtime, bound over their original paths (9p is slow under TCG).
if [ -s "$out/images" ]; then
  modprobe virtio_blk && modprobe ext4 || fail "modprobe virtio_blk/ext4 failed"
  declare -A by_label=()
  for dev in /dev/vd[a-z]; do
    [ -b "$dev" ] || continue
    by_label["$(blkid -o value -s LABEL "$dev" 2>/dev/null)"]="$dev"
  done
  while IFS=$'\t' read -r label _image dir; do
    dev="${by_label[$label]:-}"
    [ -n "$dev" ] || fail "runtime image $label (for $dir) not attached"
    mkdir -p "/tmp/with_vcan_images/$label"
    mount -t ext4 -o ro,noatime "$dev" "/tmp/with_vcan_images/$label" && mount --bind "/tmp/with_vcan_images/$label" "$dir" \
      || fail "cannot mount $dev over $dir"
  done < "$out/images"
fi

# shellcheck disable=SC1091
source "$out/env.sh"
export PATH="$PATH:/usr/sbin:/sbin"
# TMPDIR on the guest's own tmpfs: pytest's capture files are unlinked open files, and 9p (the --out
# share) fails ftruncate on those with ENOENT, which broke every test after the first failure.
mkdir -p /tmp/with_vcan_tmp
export HOME="$out/home" TMPDIR=/tmp/with_vcan_tmp ROS_LOG_DIR="$out/ros_log" PYTHONDONTWRITEBYTECODE=1
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
export PYTEST_ADDOPTS="${PYTEST_ADDOPTS:+$PYTEST_ADDOPTS }-o cache_dir=$out/pytest_cache"
export WITH_VCAN=vm WITH_VCAN_OUT="$out"

timeout_s="$(cat "$out/timeout_s")"
timeout --kill-after=15 "$timeout_s" bash "$out/cmd.sh" < /dev/null 2>&1 | tee "$out/console.log"
rc="${PIPESTATUS[0]}"
echo "$rc" > "$out/exit_code"
sync
exit "$rc"
