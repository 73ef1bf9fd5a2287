"""Validation campaigns of terrafmu systems on Dask: Monte Carlo and sensitivity designs over
scenario numbers (soil, load, grade, wheel design, setpoint), each sample a full system run
of our FMUs in our master (`terrafmu batch`). See docs/campaigns.md."""
