"""Visual grounding (paper III-C): camera model and projection, the overlay, the prompt, selectors,
and the asynchronous latency-compensated scheduler."""
