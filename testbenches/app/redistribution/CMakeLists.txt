# sehdr redistribution: the contract files, flag checks, unwritable outputs
# (the step test itself: testbenches/rc).
sehdr_add_test(test_redistribution SOURCES test_redistribution_command.cpp LIBS sehdr_app)
