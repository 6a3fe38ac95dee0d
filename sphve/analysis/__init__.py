"""Analysis of results: post-processing of output files (`post`), the paper's benchmark figures
(`paper_figures`) and the statistics of time series (`statistics`)."""
