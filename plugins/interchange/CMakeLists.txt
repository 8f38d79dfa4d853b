# Interchange with the lighting industry's files: IES LM-63 far-field photometry (export of
# a light field's far field, and a reader).
nearfield_library(interchange SOURCES src/ies.cpp)
target_link_libraries(nearfield_interchange PUBLIC nearfield::sdk)
