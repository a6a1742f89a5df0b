drain_per_second: 0.5
