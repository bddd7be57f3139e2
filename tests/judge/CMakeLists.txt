g2p_test(NAME judge_test SOURCES judge_test.cc DEPS g2p::judge LABELS judge)
