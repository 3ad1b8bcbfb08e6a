# montecarlo layer (campaign driver) — see issue 5
