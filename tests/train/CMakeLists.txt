# SPDX-License-Identifier: MIT
if(TARGET posendf_train)
  bodyfit_add_test(NAME train/posendf_train_test SRCS posendf_train_test.cc LINK_LIBS posendf_train)
endif()
if(TARGET posendf_train)
  bodyfit_add_test(NAME train/exact_distance_prior_test SRCS exact_distance_prior_test.cc LINK_LIBS posendf_train)
endif()
