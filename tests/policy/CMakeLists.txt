g2p_test(NAME policy_test SOURCES policy_test.cc DEPS g2p::policy g2p::model TIMEOUT 600)
