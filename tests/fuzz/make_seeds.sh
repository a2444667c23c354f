#!/usr/bin/env bash
# Writes the seed inputs of the fuzz harnesses into OUTDIR/<harness>/ from
# the committed examples: scene files, the DSMC and figure TSVs (trimmed to
# their first ~3 KB at a line end), snapshot TSVs from tiny `kinsolve
# steady` runs, and option strings.  Each input starts with the harness's
# mode byte (see the comment at the top of tests/fuzz/fuzz_<harness>.c).
# Usage (from anywhere): tests/fuzz/make_seeds.sh OUTDIR path/to/kinsolve
set -euo pipefail
out=$1
bin=$(cd "$(dirname "$2")" && pwd)/$(basename "$2")
cd "$(dirname "$0")/../.."
mkdir -p "$out"/{scene,init,table,opts}
seed() { # seed HARNESS MODE-BYTES CONTENT-FILE|-   (named by the SHA-1, as libFuzzer does)
  local f="$out/$1/.new"
  { printf '%b' "$2"; if [ "$3" = - ]; then cat; else cat "$3"; fi; } > "$f"
  mv "$f" "$out/$1/$(sha1sum < "$f" | cut -c1-40)"
}
trim() { head -c 3000 "$1" | sed '$d'; } # whole lines, ~3 KB

# scene: mode '0' text, '1' file, '2'..: --set on a built-in ('2' fig1,
# '5' fig2, '8' fig3, ';' fig4, '>' default)
for f in data/figures/*/scene.txt data/dsmc/*/scene.txt; do
  seed scene 0 "$f"
  seed scene 1 "$f"
done
printf 'name = default\nalpha = 0.8\nstate = gauss 200\nstate = gauss 10\nmodules = solver, sonine\nobservables = a2\ntmax = 6\nnout = 121\nfigure = temperature\nfigure.logy = 1\nout = out\n' | seed scene 0 -
printf '# a comment\ndim = 3\nstate = bigauss:1,2,3 5 # three temperatures\nstate = square 1e8\nmodules = solver, sonine, dsmc\nobservables = a2, a3, snapshots, hist\nsonine.closures = hydro, a2zero, kinetic\nfigure = a2_delta\nfigure.xrange = -1:1\ndsmc.data = data/dsmc/fig2\ndsmc.seed = 9007199254740992\n' | seed scene 0 -
printf 'state = gauss 1\r\nalpha\t=\t1\r\nfigure = none\r\n' | seed scene 1 -
printf 'alpha=0.9\0state=bigauss:1.5,0.5 10\0state=square 2\0dim=3\0out=x/y\0figure.yrange=-0.1:0.02' | seed scene 2 -
printf 'modules=dsmc\0observables=none\0dsmc.particles=1e7\0name=a-b.c_d\0threads=256' | seed scene 5 -
printf 'dim=2\0state=gauss 1e-3\0solver.L=0\0dsmc.data=stored\0compare.sigma=100' | seed scene 8 -
printf 'figure.translate_sonine=1\0figure.logy=0\0solver.grid=512\0nout=100000' | seed scene ';' -
printf 'sonine.closures=kinetic\0tmax=1e6\0ge=1e6\0dsmc.hist_bins=0\0compare.finite_n_T=0' | seed scene '>' -

# opts: --max-memory ('S') and --max-time ('D') values
for v in 512M 2G 1.5G 1048576 3T 2X 1e9 -1G 0.5K 1.G .5G 2GB 99999999999999999999G 1M5; do
  printf '%s' "$v" | seed opts 'S_' -
done
for v in 90m 12h 7d none 3600 0 1x 1e3 40000d nan 1.5h; do
  printf '%s' "$v" | seed opts 'D_' -
done

# init: mode '0' spec, '1' snapshot d=2 n=8, '2' d=2 n=16, '3' d=3 n=8
for s in gauss square bigauss:1.5,0.5 bigauss:1,2,3 bigauss:1,2 bigauss:0.5,1e-3,2 file:snap.tsv \
         bigauss:1e400,1 bigauss:-1,2 bigauss:1,,2 'bigauss:1,2,' bigauss:nan,1 bigauss:0x1p3,1 file:; do
  printf '%s' "$s" | seed init 0 -
done
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ks_seeds.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
for spec in "1 2 8" "2 2 16" "3 3 8"; do
  set -- $spec
  "$bin" steady --dim "$2" --grid "$3" --out "$tmp/s$1" >/dev/null 2>&1
  seed init "$1" "$tmp/s$1/steady_snapshot.tsv"
  seed table "" "$tmp/s$1/steady_radial.tsv"
done
# a snapshot with a wrong coordinate and one with a bad row
sed '5s/^[^\t]*/0.5/' "$tmp/s1/steady_snapshot.tsv" | seed init 1 -
sed '7s/\t[^\t]*$/\tx/' "$tmp/s1/steady_snapshot.tsv" | seed init 1 -

# table: the stored DSMC files (what compare and dsmc.data read), figure TSVs
for f in data/dsmc/*/*.tsv data/figures/fig2/*.tsv data/figures/fig1/sonine_curve.tsv; do
  trim "$f" | seed table "" -
done
printf '# c\nt\tT\tT_se\n0\t1\t0.1\n1\t0.5\t0.1\n' | seed table "" -
printf 't\tT\r\n1\t2\r\n\r\n3\t4\r\n' | seed table "" -

# opts: mode byte ('0' double, '1' long, '2' int, '3' list, '4' choice,
# '5' argv), option byte (index into the harness's range tables), value
for v in 1e-3 nan 0x10 1e400 12abc 0.8 1 0 -0 inf ' 1' 1e-320 0x1p-3 '' 5e-324 1.0000000000000002 \
         '1 ' +.5 1e6 100; do
  printf '%s' "$v" | seed opts '0\x00' -
  printf '%s' "$v" | seed opts '0\x02' -
done
for v in 10 0x10 9223372036854775808 -1 512 08 ' 8' 2147483648 -9223372036854775809 3 1e3; do
  printf '%s' "$v" | seed opts '1\x06' -
  printf '%s' "$v" | seed opts '2\x01' -
done
for v in 0.5,0.9 ,, 1,nan 1e-3,2,3,4 0.1,,0.2 ',1' 1e400,1; do
  printf '%s' "$v" | seed opts '3\x04' -
done
for v in hard maxwell bdf adams '' x; do
  printf '%s' "$v" | seed opts '4\x00' -
  printf '%s' "$v" | seed opts '4\x01' -
done
printf -- '--alpha\0000.5\000--dim\0003\000--grid=64\000--threads\000--out\000' | seed opts '5\x00' -
printf -- '--ge=2\000--out=\000--times\0001,2,3\000--json\000--alpha' | seed opts '5\x00' -
printf -- '--out\000dir\000--threads=300\000--grid\000--dim=4' | seed opts '5\x00' -
echo "seeds: $(find "$out" -type f | wc -l) inputs in $out" >&2
