# benchmarks — see issue 7
