#include "render/gl_objects.hpp"

#include "patchwork/error.hpp"

#include <fstream>
#include <sstream>
#include <vector>

namespace patchwork::render {

void delete_buffer(GLuint id) { glDeleteBuffers(1, &id); }
void delete_vertex_array(GLuint id) { glDeleteVertexArrays(1, &id); }
void delete_program(GLuint id) { glDeleteProgram(id); }

GlBuffer make_buffer() {
    GLuint id = 0;
    glGenBuffers(1, &id);
    return GlBuffer(id);
}

GlVertexArray make_vertex_array() {
    GLuint id = 0;
    glGenVertexArrays(1, &id);
    return GlVertexArray(id);
}

namespace {

std::string read_file(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw Error("cannot read shader '" + path + "'");
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

GLuint compile(GLenum type, const std::string& path) {
    const std::string source = read_file(path);
    const GLuint shader = glCreateShader(type);
    const char* text = source.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &len);
        std::vector<char> log(static_cast<size_t>(len) + 1);
        glGetShaderInfoLog(shader, len, nullptr, log.data());
        glDeleteShader(shader);
        throw Error("shader '" + path + "' does not compile:\n" + log.data());
    }
    return shader;
}

} // namespace

GlProgram GlProgram::from_files(const std::string& vertex_file, const std::string& fragment_file) {
    const GLuint vs = compile(GL_VERTEX_SHADER, vertex_file);
    GLuint fs = 0;
    try {
        fs = compile(GL_FRAGMENT_SHADER, fragment_file);
    } catch (...) {
        glDeleteShader(vs);
        throw;
    }
    GlProgram p;
    p.name_ = GlName<delete_program>(glCreateProgram());
    glAttachShader(p.id(), vs);
    glAttachShader(p.id(), fs);
    glLinkProgram(p.id());
    glDeleteShader(vs);
    glDeleteShader(fs);
    GLint ok = 0;
    glGetProgramiv(p.id(), GL_LINK_STATUS, &ok);
    if (!ok) {
        GLint len = 0;
        glGetProgramiv(p.id(), GL_INFO_LOG_LENGTH, &len);
        std::vector<char> log(static_cast<size_t>(len) + 1);
        glGetProgramInfoLog(p.id(), len, nullptr, log.data());
        throw Error("shaders '" + vertex_file + "' and '" + fragment_file + "' do not link:\n" + log.data());
    }
    return p;
}

GLint GlProgram::uniform(const char* name) {
    auto it = uniforms_.find(name);
    if (it != uniforms_.end()) return it->second;
    const GLint loc = glGetUniformLocation(id(), name);
    uniforms_.emplace(name, loc);
    return loc;
}

} // namespace patchwork::render
