#include "render/shader_program.h"

#include <algorithm>
#include <stdexcept>
#include <vector>

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>

namespace textile::render {
namespace {

// The driver's log of a shader or program (glGetShaderInfoLog or glGetProgramInfoLog).
template <typename GetIv, typename GetLog>
std::string InfoLog(GLuint object, GetIv get_iv, GetLog get_log) {
  GLint length = 0;
  get_iv(object, GL_INFO_LOG_LENGTH, &length);
  std::vector<char> log(std::max(length, 1));
  get_log(object, length, nullptr, log.data());
  return log.data();
}

GLuint Compile(const std::string& name, GLenum type, const std::string& source) {
  const GLuint shader = glCreateShader(type);
  const char* text = source.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    const std::string log = InfoLog(shader, glGetShaderiv, glGetShaderInfoLog);
    glDeleteShader(shader);
    throw std::runtime_error("shader " + name + (type == GL_VERTEX_SHADER ? " (vertex)" : " (fragment)") +
                             " does not compile: " + log);
  }
  return shader;
}

}  // namespace

ShaderProgram::ShaderProgram(const std::string& name, const std::string& vertex_source,
                             const std::string& fragment_source)
    : name_(name) {
  const GLuint vs = Compile(name, GL_VERTEX_SHADER, vertex_source);
  const GLuint fs = Compile(name, GL_FRAGMENT_SHADER, fragment_source);
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program_, GL_LINK_STATUS, &ok);
  if (!ok) {
    const std::string log = InfoLog(program_, glGetProgramiv, glGetProgramInfoLog);
    glDeleteProgram(program_);
    throw std::runtime_error("shader " + name + " does not link: " + log);
  }
}

ShaderProgram::~ShaderProgram() {
  if (program_) glDeleteProgram(program_);
}

void ShaderProgram::Use() const { glUseProgram(program_); }

int ShaderProgram::Uniform(const std::string& name) {
  const auto it = uniforms_.find(name);
  if (it != uniforms_.end()) return it->second;
  const int location = glGetUniformLocation(program_, name.c_str());
  uniforms_[name] = location;
  return location;
}

}  // namespace textile::render
