# `crackle fit` (issue 22): the crackling-noise statistics of any sample. Reading (input), the five
# laws with exact normalisations and samplers (models), and the whole analysis with x_min, bootstrap
# errors, goodness-of-fit p-values and likelihood ratios (dataset). Built on crackle_analysis.
crackle_library(crackle_fit)
target_link_libraries(crackle_fit PUBLIC crackle_analysis nlohmann_json::nlohmann_json PRIVATE fmt::fmt)
