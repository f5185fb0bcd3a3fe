crackle_test(render_test LABEL unit SOURCES render_test.cpp LIBS crackle_render crackle_model)
crackle_test(movie_test LABEL unit SOURCES movie_test.cpp LIBS crackle_render crackle_model)
