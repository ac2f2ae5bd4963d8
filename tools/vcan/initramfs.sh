#!/usr/bin/env bash
# initramfs.sh KERNEL_VERSION OUT_DIR: prints the path of a cached initramfs for the vcan VM, building it
# when missing. It holds a static busybox, tools/vcan/init and the kernel modules the VM needs
# (decompressed: busybox insmod cannot read .ko.xz/.ko.zst), with their dependencies in load order.
set -euo pipefail
kver="$1"
out_dir="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# What the init needs: virtio-pci + 9p to mount the host root, CAN raw/BCM/gateway + vcan for the buses.
wanted=(virtio_pci 9pnet_virtio 9p can can-raw can-bcm can-gw vcan)

busybox=""
for b in /bin/busybox /usr/bin/busybox; do
  [ -x "$b" ] || continue
  # A dynamic busybox would find no libc in the initramfs; check when file(1) is there to tell.
  if command -v file >/dev/null && ! file -L "$b" | grep -q 'statically linked'; then continue; fi
  busybox="$b"; break
done
[ -n "$busybox" ] || { echo "vcan: need a static busybox (apt-get install busybox-static)" >&2; exit 1; }

order=()
declare -A seen=()
add_module() {
  local m="$1" d
  [ -n "${seen[$m]:-}" ] && return 0
  seen[$m]=1
  local deps
  deps="$(modinfo -k "$kver" -F depends "$m")" || { echo "vcan: module $m not found for kernel $kver" >&2; exit 1; }
  for d in ${deps//,/ }; do add_module "$d"; done
  order+=("$m")
}
for m in "${wanted[@]}"; do add_module "$m"; done

# The cache key covers everything that goes in, so editing init or the module list rebuilds it.
key="$( { echo "$kver ${order[*]}"; cat "$here/init"; sha256sum "$busybox"
          for m in "${order[@]}"; do modinfo -k "$kver" -F filename "$m"; done; } | sha256sum | cut -c1-16)"
image="$out_dir/initramfs-$kver-$key.cpio"
if [ -f "$image" ]; then echo "$image"; exit 0; fi

mkdir -p "$out_dir"
stage="$(mktemp -d "$out_dir/stage.XXXXXX")"
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/bin" "$stage/lib/modules"
cp "$busybox" "$stage/bin/busybox"
cp "$here/init" "$stage/init"
chmod 755 "$stage/init"
for m in "${order[@]}"; do
  f="$(modinfo -k "$kver" -F filename "$m")"
  case "$f" in
    *.ko.xz) xz -dc "$f" ;;
    *.ko.zst) zstd -dc "$f" ;;
    *.ko.gz) gzip -dc "$f" ;;
    *.ko) cat "$f" ;;
    *) echo "vcan: $m: unexpected module file $f" >&2; exit 1 ;;
  esac >"$stage/lib/modules/$m.ko"
  echo "$m" >>"$stage/modules.order"
done
# Uncompressed: a few MB, and the guest does not spend emulated CPU time inflating it.
(cd "$stage" && find . -print0 | LC_ALL=C sort -z | cpio --null -o -H newc --quiet) >"$stage.cpio"
mv "$stage.cpio" "$image"   # atomic: concurrent runs never see a partial image
echo "$image"
