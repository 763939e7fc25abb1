format_version: 1
seed: 2
policy: {type: knot-path}
limits: {duration_s: .inf}
