# Interchange with the lighting industry's files: IES LM-63 and EULUMDAT far-field photometry (export of
# a light field's far field, and a reader) and IES TM-25 ray files (export of any number of
# rays drawn from a light field; reading; import into the basis). Needs the runtime only.
nearfield_library(interchange SOURCES src/ies.cpp src/eulumdat.cpp src/tm25.cpp)
target_link_libraries(nearfield_interchange PUBLIC nearfield::runtime)
