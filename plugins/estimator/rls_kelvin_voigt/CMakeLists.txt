rsoi_add_plugin(rls_kelvin_voigt MANIFEST plugin.json SOURCES src/rls_kelvin_voigt.cpp LINK rsoi_estimation)
