threshold: 15.0
