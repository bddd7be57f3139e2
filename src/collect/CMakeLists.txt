# Demonstrations: the expert through the policy module's episode runner, judged, into datasets.
g2p_module(NAME collect SOURCES collect.cc
           DEPS g2p::core g2p::sim g2p::judge g2p::expert g2p::data g2p::policy
           PRIVATE_DEPS nlohmann_json::nlohmann_json)
