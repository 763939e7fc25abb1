format_version: 1
seed: 1
bogus: {a: 1}
