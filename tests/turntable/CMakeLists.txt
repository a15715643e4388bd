hilt_test(word_codec_test SOURCES word_codec_test.cpp LIBS hilt::turntable)
