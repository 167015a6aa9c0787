# The generic experiment-file schema (app::schema): YAML in, a root config struct out. yaml-cpp stays
# private to it.
add_library(app_schema STATIC config_schema.cpp)
target_include_directories(app_schema PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(app_schema PUBLIC base PRIVATE yaml-cpp)
