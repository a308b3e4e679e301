#pragma once

#include <map>
#include <string>

namespace textile::render {

// A linked GLSL program; compile and link errors throw std::runtime_error with the driver's log.
// Needs a current context; destroy it on the same thread.
class ShaderProgram {
 public:
  ShaderProgram(const std::string& name, const std::string& vertex_source,
                const std::string& fragment_source);
  ~ShaderProgram();
  ShaderProgram(const ShaderProgram&) = delete;
  ShaderProgram& operator=(const ShaderProgram&) = delete;

  unsigned id() const { return program_; }
  void Use() const;
  // -1 for a uniform the compiler optimised away (setting it is then a no-op, as in GL).
  int Uniform(const std::string& name);

 private:
  std::string name_;
  unsigned program_ = 0;
  std::map<std::string, int> uniforms_;
};

}  // namespace textile::render
