a: &x {every: 3}
detect: *x
