# Unit tests of the UGV core (rdv::ugv_core): simulated UGV patrol/detour timeline and the
# UGV executor, no DDS. Named ugv.<Suite>.<Test> in ctest, label `unit`.
rdv_add_unit_test(test_ugv_core PREFIX "ugv." LIBS rdv::ugv_core SOURCES test_ugv_core.cpp)
