uvp_add_unit_test(test_servo test_servo_driver.cpp LIBS uvp_servo)
