#!/bin/bash
# Ground truth on the shared characters: every contact motion `tactile make-motion` can author
# on each of the five shared characters (CesiumMan, the GDQuest mannequin, the KayKit
# Barbarian, the male base mesh, the Quaternius Monk), then one case per ordered pair of
# characters that both have it: the source is the motion on one, the target the other's file,
# the reference the same motion authored on the target. The files derive from third-party
# characters, so they are written to a scratch folder, never to the repository.
#
#   assets/eval/shared-authored.sh [OUT_DIR]        (default /tmp/tactile-shared-authored)
#   build/tactile eval --cases OUT_DIR/cases.json --methods copy,copy-ik,optimize,network+eso
#
# Run from the repository root after ./tactile.sh build; needs ../shared/data beside it.
set -euo pipefail
out=${1:-/tmp/tactile-shared-authored}
tactile=${TACTILE:-build/tactile}
data=$(cd "$(dirname "$0")/../../.." && pwd)/shared/data/characters
[ -d "$data" ] || { echo "shared-authored.sh: $data not found" >&2; exit 1; }
command -v "$tactile" > /dev/null || { echo "shared-authored.sh: $tactile not found (./tactile.sh build)" >&2; exit 1; }
mkdir -p "$out"
characters="cesium_man/CesiumMan.glb gdquest_mannequiny/mannequiny-0.3.0.glb
  kaykit_adventurers/Barbarian.glb male_base_mesh/male_base_mesh.glb quaternius_rpg_monk/Monk.gltf"
motions="clap hands-on-hips arms-crossed hand-on-head hands-on-knees hand-on-chest"
for c in $characters; do
  n=$(basename "${c%.*}")
  for m in $motions; do
    # Facing +Z as the sources do (the male base mesh faces +X in its file): retargets keep the
    # source's facing, so a reference facing the file's forward would differ by a quarter turn.
    # A motion the character cannot perform exits 1 and writes nothing: drop any earlier file.
    rm -f "$out/$n-$m.glb"
    code=0
    "$tactile" make-motion --character "$data/$c" --motion "$m" --out "$out/$n-$m.glb" \
      --facing standard --no-annotation --quiet > /dev/null 2> "$out/$n-$m.err" || code=$?
    if [ "$code" = 1 ]; then
      echo "not authored: $n $m: $(tail -1 "$out/$n-$m.err" | sed 's/.*error: [^:]*: //')"
    elif [ "$code" != 0 ]; then
      echo "shared-authored.sh: make-motion $n $m exited $code:" >&2
      cat "$out/$n-$m.err" >&2
      exit 1
    fi
    rm -f "$out/$n-$m.err"
  done
done
python3 - "$out" "$data" "$characters" "$motions" > "$out/cases.json.partial" << 'PY'
import json, os, sys
out, data, characters, motions = sys.argv[1], sys.argv[2], sys.argv[3].split(), sys.argv[4].split()
name = lambda c: os.path.basename(c).rsplit('.', 1)[0]
cases = [{'name': f'{m}: {name(s)} -> {name(t)}', 'source': f'{name(s)}-{m}.glb',
          'target': f'{data}/{t}', 'reference': f'{name(t)}-{m}.glb'}
         for m in motions for s in characters for t in characters
         if s != t and all(os.path.exists(f'{out}/{name(c)}-{m}.glb') for c in (s, t))]
print(json.dumps(cases, indent=1))
PY
count=$(python3 -c "import json,sys; print(len(json.load(open(sys.argv[1]))))" "$out/cases.json.partial")
[ "$count" -gt 0 ] || { echo "shared-authored.sh: no cases (no motion authored twice)" >&2; exit 1; }
mv "$out/cases.json.partial" "$out/cases.json"
echo "wrote $out/cases.json: $count cases"
