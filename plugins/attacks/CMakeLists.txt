# One shared library per attack, as the paper's four attack sources.
advpr_add_plugin(attack_flat flat.cpp)
advpr_add_plugin(attack_random random.cpp)
advpr_add_plugin(attack_query query.cpp)
advpr_add_plugin(attack_reference reference.cpp)
