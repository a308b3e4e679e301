# Modules in dependency order; each folder owns one library (textile::<module>), and every
# program of the indexer (tools, benchmarks) lives in tools/.
#   core   types (Surface, PhotometricSample), errors, numbers, timing
#   store  the RocksDB feature store, its record codecs and the GPU maps it stores
#   io     file formats: npy, DiLiGenT directories, manifests, surface directories
#   photometric, synth, features, index   the methods and the MPI job
#   calibration  the lights of a capture rig from mirror and matte spheres (textile-calibrate)
#   serving  what the gRPC servers and clients share: credentials, limits, the server lifetime
foreach(module core store io photometric calibration synth features index serving tools)
  add_subdirectory(${module})
endforeach()
