hilt_test(word_codec_test SOURCES word_codec_test.cpp LIBS hilt::turntable)
hilt_test(attitude_test SOURCES attitude_test.cpp LIBS hilt::turntable)
