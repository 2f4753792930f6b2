# The research harness beside the product: the source study's experiments (`recal experiment`), its baseline method
# (study_keypoint_icp: ICP on lifted keypoint clouds) and the plots and reports of the experiments. Built for the CLI,
# its tests (tests/experiments) and the benchmarks; one internal library, recal::lab, that is never installed: none of
# it is library API. Its headers are lab/include/recal/lab/*.hpp.
add_subdirectory(src)
