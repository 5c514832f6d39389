// RAII owners of OpenGL objects: each is created with its owner and deleted with it, and can
// be moved but not copied. GL lives in src/render only (DESIGN.md §3).
#pragma once

#include <epoxy/gl.h>

#include <string>
#include <unordered_map>
#include <utility>

namespace patchwork::render {

template <void (*Delete)(GLuint)>
class GlName {
public:
    GlName() = default;
    explicit GlName(GLuint id) : id_(id) {}
    ~GlName() { reset(); }
    GlName(GlName&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
    GlName& operator=(GlName&& o) noexcept {
        if (this != &o) reset(), id_ = std::exchange(o.id_, 0);
        return *this;
    }
    GlName(const GlName&) = delete;
    GlName& operator=(const GlName&) = delete;
    GLuint id() const { return id_; }
    void reset() {
        if (id_) Delete(id_);
        id_ = 0;
    }

private:
    GLuint id_ = 0;
};

void delete_buffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_program(GLuint id);

using GlBuffer = GlName<delete_buffer>;
using GlVertexArray = GlName<delete_vertex_array>;

GlBuffer make_buffer();
GlVertexArray make_vertex_array();

/// A linked shader program. Compile and link errors throw patchwork::Error with the log.
class GlProgram {
public:
    GlProgram() = default;
    /// Compiles `vertex_file` and `fragment_file` (GLSL source files) and links them.
    static GlProgram from_files(const std::string& vertex_file, const std::string& fragment_file);
    GLuint id() const { return name_.id(); }
    /// Uniform location (cached); -1 when the shader does not use it.
    GLint uniform(const char* name);

private:
    GlName<delete_program> name_;
    std::unordered_map<std::string, GLint> uniforms_;
};

} // namespace patchwork::render
