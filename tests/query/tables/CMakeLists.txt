foreach(name projection cluster_index feature_record)
  textile_add_test(NAME tables_${name}_test SRCS ${name}_test.cc
    DEPS textile::search textile::tables textile::testing_query)
endforeach()
