bodyfit_add_test(NAME fit/losses_test SRCS losses_test.cc LINK_LIBS bodyfit_fit)
bodyfit_add_test(NAME fit/cost_functions_test SRCS cost_functions_test.cc LINK_LIBS bodyfit_fit)
bodyfit_add_test(NAME fit/fitter_test SRCS fitter_test.cc LINK_LIBS bodyfit_fit)
bodyfit_add_test(NAME fit/bench_metrics_test SRCS bench_metrics_test.cc LINK_LIBS bodyfit_fit)
