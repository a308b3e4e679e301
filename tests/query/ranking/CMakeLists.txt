foreach(name distance_transform fusion_defaults)
  textile_add_test(NAME ranking_${name}_test SRCS ${name}_test.cc DEPS textile::ranking)
endforeach()
