#!/usr/bin/env bash
# Runs CMD with a real SocketCAN vcan0 up and exits with CMD's exit code.
#   scripts/with_vcan.sh [--native|--vm] [--timeout S] [--out DIR] [--rwdir DIR]... [--] CMD [ARG...]
#   e.g. source scripts/env.sh && scripts/with_vcan.sh python -m pytest -m vcan tests/vcan
#
# native: when vcan0 exists, or `modprobe vcan` + `ip link add dev vcan0 type vcan` work here (root or
#         passwordless sudo); a vcan0 created here is deleted again afterwards.
# vm:     otherwise (or with --vm) CMD runs inside a virtme-ng VM (QEMU TCG, Debian's kernel) that sees
#         this machine's filesystem read-only; only --out DIR (default: a fresh /tmp/octavia-vcan.*) and
#         each --rwdir DIR are writable and written back. The guest gets HOME, ROS_LOG_DIR and the
#         pytest cache inside --out, TMPDIR on its own tmpfs, PYTHONDONTWRITEBYTECODE=1, and a whitelisted copy of this environment
#         (PATH, VIRTUAL_ENV, PYTHONPATH, LD_LIBRARY_PATH, AMENT_*, ROS_*, RMW_*, CAN_*, OCTAVIA_*, PYTEST_*;
#         more with WITH_VCAN_PASS_ENV="VAR1 VAR2"). The Python runtime is handed to the guest as read-only
#         ext4 images (cached in WITH_VCAN_CACHE) because imports over 9p under TCG take minutes.
# Missing tools are installed (apt: can-utils; VM also qemu-system-x86 linux-image-amd64 busybox-static
# kmod; pip into .venv: virtme-ng==1.42). Everything is bounded by --timeout (default 900 s for CMD;
# the VM gets its boot allowance on top and is killed if it does not power off).
# Env: WITH_VCAN_MODE=auto|native|vm  WITH_VCAN_TIMEOUT  WITH_VCAN_KERNEL=/boot/vmlinuz-...
#      WITH_VCAN_MEMORY (3G)  WITH_VCAN_CPUS (host cores, max 4)  WITH_VCAN_KVM=1 (try KVM; hangs nested)
#      WITH_VCAN_IMAGES=0 (no runtime images)  WITH_VCAN_CACHE (default ~/.cache/octavia-hil/vcan)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
HELPERS="$ROOT/scripts/vcan"
VIRTME_NG_VERSION=1.42
BOOT_ALLOWANCE_S=240
say() { printf 'with_vcan: %s\n' "$*" >&2; }
die() { printf 'with_vcan: ERROR: %s\n' "$*" >&2; exit 125; }

mode="${WITH_VCAN_MODE:-auto}"
timeout_s="${WITH_VCAN_TIMEOUT:-900}"
out_dir="${WITH_VCAN_OUT:-}"
rwdirs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --native) mode=native; shift ;;
    --vm) mode=vm; shift ;;
    --timeout) timeout_s="${2:?--timeout needs seconds}"; shift 2 ;;
    --out) out_dir="${2:?--out needs a directory}"; shift 2 ;;
    --rwdir) rwdirs+=("$(cd "${2:?--rwdir needs a directory}" && pwd)"); shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    --) shift; break ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) break ;;
  esac
done
[ $# -gt 0 ] || die "no command given. Usage: scripts/with_vcan.sh [--native|--vm] [--timeout S] [--] CMD [ARG...]"
case "$mode" in auto|native|vm) ;; *) die "WITH_VCAN_MODE=$mode: expected auto, native or vm" ;; esac
case "$timeout_s" in ''|*[!0-9]*) die "--timeout $timeout_s: expected whole seconds" ;; esac

# --- privileges and packages -----------------------------------------------------------------
SUDO=()
have_root() {
  if [ "$(id -u)" = 0 ]; then SUDO=(); return 0; fi
  if command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then SUDO=(sudo -n); return 0; fi
  return 1
}

apt_updated=0
apt_install() {  # apt_install PKG...: install with apt-get (one update per run), or say what is needed
  if ! command -v apt-get >/dev/null 2>&1; then
    die "missing: $*; this is not a Debian/Ubuntu machine: install the equivalent packages yourself"
  fi
  have_root || die "missing: $*; run as root or: sudo apt-get install -y $*"
  say "installing with apt-get: $*"
  if [ "$apt_updated" = 0 ]; then
    "${SUDO[@]}" apt-get update -qq >&2 || die "apt-get update failed"
    apt_updated=1
  fi
  DEBIAN_FRONTEND=noninteractive "${SUDO[@]}" apt-get install -y -qq "$@" >&2 || die "apt-get install $* failed"
}

ensure_can_utils() {
  if ! command -v candump >/dev/null 2>&1 || ! command -v canplayer >/dev/null 2>&1; then
    apt_install can-utils
  fi
}

# --- native ------------------------------------------------------------------------------------
created_vcan=0
native_up() {  # 0 when vcan0 is up here (created by us: created_vcan=1)
  if [ -e /sys/class/net/vcan0 ]; then
    if ! grep -q up /sys/class/net/vcan0/operstate 2>/dev/null && ! ip link show vcan0 | grep -q '<.*UP'; then
      have_root && "${SUDO[@]}" ip link set up vcan0 2>/dev/null || return 1
    fi
    say "vcan0 already exists: using it (left as it is afterwards)"
    return 0
  fi
  have_root || { say "no root/sudo: cannot create vcan0 here"; return 1; }
  command -v modprobe >/dev/null 2>&1 && "${SUDO[@]}" modprobe vcan 2>/dev/null || true
  if "${SUDO[@]}" ip link add dev vcan0 type vcan 2>/dev/null; then
    created_vcan=1
    "${SUDO[@]}" ip link set up vcan0 || return 1
    say "created vcan0 on this host's kernel ($(uname -r))"
    return 0
  fi
  say "this kernel ($(uname -r)) cannot create vcan0 (no CONFIG_CAN_VCAN): using a VM"
  return 1
}

native_cleanup() {
  if [ "$created_vcan" = 1 ] && [ -e /sys/class/net/vcan0 ]; then
    "${SUDO[@]}" ip link del dev vcan0 && say "deleted vcan0"
  fi
}

child=""
forward_signal() {  # Ctrl-C / SIGTERM: end our child (by its PID), then fall through to cleanup
  if [ -n "$child" ]; then kill -TERM "$child" 2>/dev/null || true; fi
}

run_bounded() {  # run_bounded SECONDS CMD...: CMD under timeout(1), our signals forwarded; returns its rc
  local limit="$1"; shift
  trap forward_signal INT TERM
  timeout --kill-after=15 "$limit" "$@" &
  child=$!
  local rc=0
  while :; do
    wait "$child" && rc=0 || rc=$?
    kill -0 "$child" 2>/dev/null || break   # wait was interrupted by a signal: keep waiting
  done
  child=""
  trap - INT TERM
  return "$rc"
}

run_native() {
  ensure_can_utils
  trap native_cleanup EXIT
  say "running natively (timeout ${timeout_s} s): $*"
  export WITH_VCAN=native
  local rc=0
  run_bounded "$timeout_s" "$@" || rc=$?
  [ "$rc" = 124 ] && say "timed out after ${timeout_s} s"
  exit "$rc"
}

# --- VM ------------------------------------------------------------------------------------------
find_kernel() {  # newest readable /boot/vmlinuz-* whose modules include vcan
  local k ver
  if [ -n "${WITH_VCAN_KERNEL:-}" ]; then echo "$WITH_VCAN_KERNEL"; return 0; fi
  for k in $(ls -1v /boot/vmlinuz-* 2>/dev/null | tac); do
    ver="${k#/boot/vmlinuz-}"
    [ -r "$k" ] && ls /lib/modules/"$ver"/kernel/drivers/net/can/vcan.ko* >/dev/null 2>&1 && { echo "$k"; return 0; }
  done
  return 1
}

ensure_vm_tools() {
  local pkgs=()
  command -v qemu-system-x86_64 >/dev/null 2>&1 || pkgs+=(qemu-system-x86)
  command -v busybox >/dev/null 2>&1 || pkgs+=(busybox-static)
  command -v modprobe >/dev/null 2>&1 || pkgs+=(kmod)
  find_kernel >/dev/null || pkgs+=(linux-image-amd64)
  command -v candump >/dev/null 2>&1 && command -v canplayer >/dev/null 2>&1 || pkgs+=(can-utils)
  [ "${#pkgs[@]}" -eq 0 ] || apt_install "${pkgs[@]}"
  KERNEL="$(find_kernel)" || die "no kernel with the vcan module under /boot (Debian: apt-get install linux-image-amd64)"
  [ -x "$ROOT/.venv/bin/python" ] || { say "no .venv yet: running scripts/setup.sh"; bash "$ROOT/scripts/setup.sh" >&2; }
  if [ "$("$ROOT/.venv/bin/python" -c 'import importlib.metadata as m; print(m.version("virtme-ng"))' 2>/dev/null)" != "$VIRTME_NG_VERSION" ]; then
    say "installing virtme-ng==$VIRTME_NG_VERSION into .venv (pip)"
    "$ROOT/.venv/bin/python" -m pip install --disable-pip-version-check -q "virtme-ng==$VIRTME_NG_VERSION" >&2 \
      || die "pip install virtme-ng==$VIRTME_NG_VERSION failed"
  fi
  VNG="$ROOT/.venv/bin/vng"
}

runtime_dirs() {  # the directories Python loads from: the venv and the interpreter's prefix (or stdlib)
  local py="${VIRTUAL_ENV:-$ROOT/.venv}/bin/python"
  [ -x "$py" ] || py="$ROOT/.venv/bin/python"
  "$py" - <<'EOF'
import os, sys, sysconfig
dirs = [sys.prefix]
base = os.path.realpath(sys.base_prefix)
dirs.append(sysconfig.get_paths()["stdlib"] if base in ("/usr", "/usr/local") else base)
if os.path.isfile("/opt/ros/jazzy/setup.bash") and not os.environ.get("OCTAVIA_HIL_USE_WHEELS"):
    dirs.append("/opt/ros/jazzy")
for d in dict.fromkeys(os.path.realpath(d) for d in dirs):
    print(d)
EOF
}

build_images() {  # writes "label<TAB>image<TAB>dir" lines to $1
  local manifest="$1" cache="${WITH_VCAN_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/octavia-hil/vcan}" i=0 dir
  : > "$manifest"
  [ "${WITH_VCAN_IMAGES:-1}" = 1 ] || { say "runtime images disabled: imports go over 9p (slow)"; return 0; }
  command -v mke2fs >/dev/null 2>&1 || { say "no mke2fs (e2fsprogs): imports go over 9p (slow)"; return 0; }
  mkdir -p "$cache"
  while IFS= read -r dir; do
    local name stamp image files bytes
    name="$(printf '%s' "$dir" | tr '/' '_' | sed 's/^_//')"
    stamp="$(find "$dir" -printf '%T@ %s %p\n' 2>/dev/null | sha256sum | cut -c1-16)"
    image="$cache/$name-$stamp.img"
    if [ ! -f "$image" ]; then
      rm -f "$cache/$name"-*.img
      files="$(find "$dir" | wc -l)"; bytes="$(du -sb "$dir" | cut -f1)"
      say "building the read-only runtime image of $dir ($((bytes / 1048576)) MB, once per change) in $cache"
      mke2fs -q -t ext4 -O ^has_journal -L "octvcan$i" -N "$((files + files / 4 + 1024))" -d "$dir" \
        "$image.tmp" "$(((bytes + bytes / 4) / 1048576 + 128))M" >&2 || die "mke2fs of $dir failed"
      mv "$image.tmp" "$image"
    fi
    printf 'octvcan%s\t%s\t%s\n' "$i" "$image" "$dir" >> "$manifest"
    i=$((i + 1))
  done < <(runtime_dirs)
}

write_guest_env() {  # the whitelisted environment, as shell exports
  local file="$1" var
  local pass="PATH VIRTUAL_ENV PYTHONPATH LD_LIBRARY_PATH AMENT_PREFIX_PATH CMAKE_PREFIX_PATH COLCON_PREFIX_PATH \
MPLBACKEND LANG LC_ALL TERM CI PYTEST_ADDOPTS ${WITH_VCAN_PASS_ENV:-}"
  : > "$file"
  for var in $pass $(compgen -e | grep -E '^(ROS_|RMW_|CAN_|OCTAVIA_|_ROS_WHEELS_)' || true); do
    [ -n "${!var+x}" ] && printf 'export %s=%q\n' "$var" "${!var}" >> "$file"
  done
  # The ROS wheels re-exec Python once to set LD_LIBRARY_PATH; do that once here instead of per process.
  if [ -x "${VIRTUAL_ENV:-/nonexistent}/bin/python" ] && [ -z "${_ROS_WHEELS_BOOTSTRAP_COMPLETE:-}" ]; then
    local ld
    ld="$("$VIRTUAL_ENV/bin/python" -c 'import os; print(os.environ.get("_ROS_WHEELS_BOOTSTRAP_COMPLETE", ""), os.environ.get("LD_LIBRARY_PATH", ""))' 2>/dev/null || true)"
    if [ "${ld%% *}" = 1 ]; then
      printf 'export LD_LIBRARY_PATH=%q _ROS_WHEELS_BOOTSTRAP_COMPLETE=1\n' "${ld#* }" >> "$file"
    fi
  fi
}

run_vm() {
  ensure_vm_tools
  if [ -z "$out_dir" ]; then out_dir="$(mktemp -d "${TMPDIR:-/tmp}/octavia-vcan.XXXXXX")"; fi
  mkdir -p "$out_dir"; out_dir="$(cd "$out_dir" && pwd)"
  rm -f "$out_dir/exit_code" "$out_dir/console.log"
  mkdir -p "$out_dir/home" "$out_dir/tmp" "$out_dir/ros_log"
  # Compiled bytecode next to the sources (gitignored) spares every guest process compiling them.
  if [ -x "${VIRTUAL_ENV:-/nonexistent}/bin/python" ]; then
    "$VIRTUAL_ENV/bin/python" -m compileall -q -j 0 "$ROOT/can_bridge" "$ROOT/nodes" "$ROOT/tests" >/dev/null 2>&1 || true
  fi
  build_images "$out_dir/images"
  write_guest_env "$out_dir/env.sh"
  { printf 'cd %q\n' "$PWD"; printf 'exec'; printf ' %q' "$@"; printf '\n'; } > "$out_dir/cmd.sh"
  echo "$timeout_s" > "$out_dir/timeout_s"

  local cpus="${WITH_VCAN_CPUS:-$(nproc)}" qemu_opts="" label image dir
  [ "$cpus" -gt 4 ] && cpus=4
  local vng_args=(--run "$KERNEL" --force-9p --user root --memory "${WITH_VCAN_MEMORY:-3G}" --cpus "$cpus"
                  --rwdir "$out_dir" --cwd "$PWD")
  [ "${WITH_VCAN_KVM:-0}" = 1 ] || vng_args+=(--disable-kvm)
  for dir in "${rwdirs[@]}"; do vng_args+=(--rwdir "$dir"); done
  while IFS=$'\t' read -r label image dir; do
    qemu_opts+=" -drive file=$image,if=virtio,format=raw,readonly=on"
  done < "$out_dir/images"
  [ -n "$qemu_opts" ] && vng_args+=("--qemu-opts=${qemu_opts# }")
  vng_args+=(--exec "bash $(printf %q "$HELPERS/guest.sh") $(printf %q "$out_dir")")

  local limit=$((timeout_s + BOOT_ALLOWANCE_S)) rc=0 started=$SECONDS
  say "booting $(basename "$KERNEL") in a virtme-ng $VIRTME_NG_VERSION VM (QEMU $([ "${WITH_VCAN_KVM:-0}" = 1 ] && echo KVM || echo TCG), $cpus CPUs), results in $out_dir"
  say "running in the VM (timeout ${timeout_s} s + ${BOOT_ALLOWANCE_S} s boot): $*"
  # Through pipes: QEMU opens /proc/self/fd/1 with O_TRUNC, which would wipe a log file we write to.
  PATH="$ROOT/.venv/bin:$PATH" run_bounded "$limit" "$VNG" "${vng_args[@]}" < /dev/null > >(cat) 2> >(cat >&2) || rc=$?
  if [ -f "$out_dir/exit_code" ]; then
    rc="$(cat "$out_dir/exit_code")"
    say "VM done after $((SECONDS - started)) s; command exit code $rc (console log: $out_dir/console.log)"
    [ "$rc" = 124 ] && say "the command timed out after ${timeout_s} s inside the VM"
    [ "$rc" = 0 ] && rm -rf "$out_dir/tmp" "$out_dir/home"   # scratch space; kept when something failed
  else
    say "the VM ended without the command's exit code after $((SECONDS - started)) s (vng/qemu rc $rc): boot failure or timeout"
    [ "$rc" = 0 ] && rc=125
  fi
  exit "$rc"
}

# --- main ----------------------------------------------------------------------------------------
case "$mode" in
  native) native_up || die "--native: vcan0 cannot be brought up on this host"; run_native "$@" ;;
  vm) run_vm "$@" ;;
  auto) if native_up; then run_native "$@"; else run_vm "$@"; fi ;;
esac
