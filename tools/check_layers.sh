#!/usr/bin/env bash
# Checks that every include of the project runs downwards between its layers:
#   controllers < io < {batch, report} < sim < episode < studies < programs (tools/cli,
#   experiments); sim and episode do not use batch (only studies and the programs run children)
# and that controllers/ includes no simulator, mesh, image or file library, and report/ (its codec
# module in report/codecs/ too) no physics. Prints each offending include as FILE:LINE: and exits
# 1 if there is one.
#   tools/check_layers.sh [ROOT]    ROOT: the tree to check (default: this checkout)
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"

# The project folders each layer may include (its own always).
declare -A allowed=(
  [controllers]="controllers"
  [engine/io]="controllers engine/io"
  [engine/batch]="controllers engine/io engine/batch"
  [engine/report]="controllers engine/io engine/report"
  [engine/report/codecs]="controllers engine/io engine/report"
  [engine/sim]="controllers engine/io engine/sim"
  [engine/episode]="controllers engine/io engine/report engine/sim engine/episode"
  [engine/studies]="controllers engine/io engine/batch engine/report engine/sim engine/episode engine/studies"
  [tools/cli]="controllers engine/io engine/batch engine/report engine/sim engine/episode engine/studies"
  [tools/python]="controllers engine/io engine/batch engine/report engine/sim engine/episode engine/studies tools/python"
  [experiments]="controllers engine/io engine/batch engine/report engine/sim engine/episode engine/studies"
)
# Third-party headers a layer must not see (extended regular expressions on the include path).
declare -A forbidden=(
  [controllers]='^(bt|Bullet|BulletSoftBody/|LinearMath/|assimp/|opencv2/|fcl/|yaml-cpp/|nlohmann/|kdl/|urdf)'
  [engine/io]='^(bt|Bullet|BulletSoftBody/|LinearMath/|assimp/|opencv2/|fcl/|kdl/|urdf)'
  [engine/batch]='^(bt|Bullet|BulletSoftBody/|LinearMath/|assimp/|opencv2/|fcl/|kdl/|urdf)'
  [engine/report]='^(bt|Bullet|BulletSoftBody/|LinearMath/|assimp/|fcl/|kdl/|urdf)'
  [engine/report/codecs]='^(bt|Bullet|BulletSoftBody/|LinearMath/|assimp/|fcl/|kdl/|urdf)'
)

bad=0
for layer in "${!allowed[@]}"; do
  [ -d "$layer" ] || continue
  while IFS= read -r hit; do
    file=${hit%%:*}
    rest=${hit#*:}
    line=${rest%%:*}
    # bash's own matching, no process per include (the check runs over every file)
    inc_re='^[^"<]*["<]([^">]*)[">]'
    [[ $rest =~ $inc_re ]] && inc=${BASH_REMATCH[1]} || inc=$rest
    if [[ $rest == *'"'* ]]; then
      dir=${inc%/*}
      [ "$dir" = "$inc" ] && dir=.
      case "$inc" in
        controllers/* | engine/*/* | tools/* | experiments/*) ;;
        *) continue ;;  # a file beside this one or a third-party header in quotes
      esac
      ok=0
      for a in ${allowed[$layer]}; do
        [ "$dir" = "$a" ] && ok=1
      done
      if ((!ok)); then
        echo "$file:$line: $layer includes $inc (only ${allowed[$layer]// /, } may be included)"
        bad=1
      fi
    elif [ -n "${forbidden[$layer]:-}" ] && [[ $inc =~ ${forbidden[$layer]} ]]; then
      echo "$file:$line: $layer includes <$inc>, a library this layer must not depend on"
      bad=1
    fi
  done < <(grep -Hn -E '^[[:space:]]*#[[:space:]]*include' \
    $(find "$layer" -maxdepth 1 -type f \( -name '*.hpp' -o -name '*.cpp' \) | sort) /dev/null ||
    true)
done
if ((bad)); then
  exit 1
fi
echo "check_layers: every include runs downwards"
