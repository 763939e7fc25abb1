sleeve: {stretch: .nan, unknown: 1}
other: [1, 2]
