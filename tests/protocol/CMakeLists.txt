pageturn_add_test(test_protocol_messages
  SOURCES test_messages.cpp
  LIBS pageturn::protocol)
pageturn_add_test(test_protocol_frame
  SOURCES test_frame.cpp
  LIBS pageturn::protocol)
