# one file per header with logic (shared helpers in policy_test_support.h); one executable
g2p_test(NAME policy_test
         SOURCES bench_test.cc episode_test.cc expert_policy_test.cc gesture2path_policy_test.cc
                 mpc_policy_test.cc
         DEPS g2p::policy g2p::model TIMEOUT 600)
