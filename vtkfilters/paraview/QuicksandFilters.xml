<ServerManagerConfiguration>
  <ProxyGroup name="filters">
    <SourceProxy name="QuicksandStress" class="vtkQuicksandStress" label="Quicksand Stress">
      <Documentation short_help="Christoffersen effective stress, p' and q in a sub-volume."
                     long_help="Christoffersen effective stress, p' and q of the contacts in a sub-volume.">
        Sums f (outer) b over the grain-grain contacts whose contact point lies in the region
        (f = normal_force + tangential_force) and divides by the region's volume; for the whole
        sample every contact, wall contacts included, over the box volume. Field data of the
        output: effective_stress (Pa, compression positive), principal_stress, p_eff, q_eff,
        region_volume (m^3), contacts_in_region.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkDataSet" />
        </DataTypeDomain>
        <InputArrayDomain name="contact_scalars" attribute_type="cell" number_of_components="1" />
        <InputArrayDomain name="contact_vectors" attribute_type="cell" number_of_components="3" />
        <Documentation>The contacts of a snapshot (one cell per contact).</Documentation>
      </InputProperty>
      <ProxyProperty name="Region" command="SetImplicitFunction">
        <ProxyListDomain name="proxy_list">
          <Proxy group="implicit_functions" name="Box" />
          <Proxy group="implicit_functions" name="Sphere" />
          <Proxy group="implicit_functions" name="Plane" />
        </ProxyListDomain>
        <Documentation>The sub-volume: a box or a sphere (volume computed), or a plane (the half
        space behind it; set Volume for the stress). The 3D widget places it; it starts on the
        input's bounds.</Documentation>
      </ProxyProperty>
      <IntVectorProperty name="WholeSample" command="SetWholeSample" number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Ignore the region and measure the whole sample.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Volume" command="SetVolume" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0" />
        <Documentation>Volume of the region (m^3) where it is not computed (a plane). Ignored
        for a box, a sphere and the whole sample.</Documentation>
      </DoubleVectorProperty>
      <StringVectorProperty name="ContactPointArray" command="SetContactPointArrayName" number_of_elements="1"
                            default_values="contact_point" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_vectors">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Contact point (m).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="BranchArray" command="SetBranchArrayName" number_of_elements="1"
                            default_values="branch" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_vectors">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Branch vector x_j - x_i, or grain centre to contact point for a wall contact (m).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="NormalForceArray" command="SetNormalForceArrayName" number_of_elements="1"
                            default_values="normal_force" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_vectors">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Elastic normal force i exerts on j (N).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="TangentialForceArray" command="SetTangentialForceArrayName" number_of_elements="1"
                            default_values="tangential_force" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_vectors">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Friction force i exerts on j (N).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="WallArray" command="SetWallArrayName" number_of_elements="1"
                            default_values="wall" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_scalars">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Wall index of a contact, -1 between two grains.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="BoxSizeArray" command="SetBoxSizeArrayName"
                            number_of_elements="1" default_values="box_size"
                            panel_visibility="advanced">
        <Documentation>Field data array with the box's current lengths (m), for the whole
        sample's volume.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ShowInMenu category="Quicksand" />
      </Hints>
    </SourceProxy>

    <SourceProxy name="QuicksandCoordination" class="vtkQuicksandCoordination"
                 label="Quicksand Coordination">
      <Documentation short_help="Contacts per grain, Cn and mechanical Cn in a sub-volume."
                     long_help="Contacts per grain, Cn and mechanical Cn of the grains in a sub-volume.">
        Counts every grain's grain-grain and wall contacts, marks the rattlers (fewer than 2
        contacts, wall contacts counted) and reports, over the grains whose centre lies in the
        region, cn (mean grain-grain contacts) and cn_mech (rattlers left out) as field data.
        Point data of the output: contact_count, wall_contact_count, rattler, in_region.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkDataSet" />
        </DataTypeDomain>
        <InputArrayDomain name="grain_scalars" attribute_type="point" number_of_components="1" />
        <Documentation>The grains of a snapshot (points with point data `id`).</Documentation>
      </InputProperty>
      <InputProperty name="Contacts" command="SetContactsConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkDataSet" />
        </DataTypeDomain>
        <InputArrayDomain name="contact_scalars" attribute_type="cell" number_of_components="1" />
        <InputArrayDomain name="contact_vectors" attribute_type="cell" number_of_components="3" />
        <Documentation>The contacts of the same snapshot (one cell per contact).</Documentation>
      </InputProperty>
      <ProxyProperty name="Region" command="SetImplicitFunction">
        <ProxyListDomain name="proxy_list">
          <Proxy group="implicit_functions" name="Box" />
          <Proxy group="implicit_functions" name="Sphere" />
          <Proxy group="implicit_functions" name="Plane" />
        </ProxyListDomain>
        <Documentation>The sub-volume: a box or a sphere (volume computed), or a plane (the half
        space behind it; set Volume for the stress). The 3D widget places it; it starts on the
        input's bounds.</Documentation>
      </ProxyProperty>
      <IntVectorProperty name="WholeSample" command="SetWholeSample" number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Ignore the region and measure the whole sample.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="GrainIdArray" command="SetGrainIdArrayName" number_of_elements="1"
                            default_values="id" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="grain_scalars">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Grain id (point data of the grains).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="FirstGrainArray" command="SetFirstGrainArrayName" number_of_elements="1"
                            default_values="id_i" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_scalars">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Id of a contact's first grain.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="SecondGrainArray" command="SetSecondGrainArrayName" number_of_elements="1"
                            default_values="id_j" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_scalars">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Id of a contact's second grain (-1 for a wall contact).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="WallArray" command="SetWallArrayName" number_of_elements="1"
                            default_values="wall" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_scalars">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Wall index of a contact, -1 between two grains.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ShowInMenu category="Quicksand" />
      </Hints>
    </SourceProxy>

    <SourceProxy name="QuicksandPoreWater" class="vtkQuicksandPoreWater"
                 label="Quicksand Pore Water">
      <Documentation short_help="Mean pore pressure, volumetric strain and water volume in a sub-volume."
                     long_help="The pore water of the cells whose centroid lies in a sub-volume.">
        Over the pore cells whose centroid lies in the region: pore_pressure_mean (Pa, sum u V /
        sum V), volumetric_strain (1 - sum V / sum V0, compression positive), water_volume (m^3)
        and cells_in_region, as field data; cell data of the output: in_region. The boundary
        layer next to the walls is no cell and is not counted.
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkDataSet" />
        </DataTypeDomain>
        <InputArrayDomain name="cell_scalars" attribute_type="cell" number_of_components="1" />
        <Documentation>The pore cells of a snapshot (pores.vtu).</Documentation>
      </InputProperty>
      <ProxyProperty name="Region" command="SetImplicitFunction">
        <ProxyListDomain name="proxy_list">
          <Proxy group="implicit_functions" name="Box" />
          <Proxy group="implicit_functions" name="Sphere" />
          <Proxy group="implicit_functions" name="Plane" />
        </ProxyListDomain>
        <Documentation>The sub-volume: a box, a sphere or a plane (the half space behind it). The
        3D widget places it; it starts on the input's bounds.</Documentation>
      </ProxyProperty>
      <IntVectorProperty name="WholeSample" command="SetWholeSample" number_of_elements="1"
                         default_values="0">
        <BooleanDomain name="bool" />
        <Documentation>Ignore the region and take every cell.</Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="PressureArray" command="SetPressureArrayName" number_of_elements="1"
                            default_values="pore_pressure" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="cell_scalars">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>A cell's pore pressure (Pa).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="VolumeArray" command="SetVolumeArrayName" number_of_elements="1"
                            default_values="volume" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="cell_scalars">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>A cell's volume now (m^3).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="ReferenceVolumeArray" command="SetReferenceVolumeArrayName" number_of_elements="1"
                            default_values="reference_volume" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="cell_scalars">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>A cell's volume at the mesh's build (m^3).</Documentation>
      </StringVectorProperty>
      <Hints>
        <ShowInMenu category="Quicksand" />
      </Hints>
    </SourceProxy>

    <SourceProxy name="QuicksandWindowMap" class="vtkQuicksandWindowMap"
                 label="Quicksand Window Map">
      <Documentation short_help="p', q, stress and Cn on a grid of windows."
                     long_help="p', q, the effective stress and Cn on a regular grid of sub-volumes.">
        Measures every window of a regular grid as Quicksand Stress and Quicksand Coordination
        measure a box. Cell data of the output image: effective_stress, principal_stress, p_eff,
        q_eff (Pa), cn, cn_mech, contacts, grains; field data window_size (m), window_overlap (per
        axis).
      </Documentation>
      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkDataSet" />
        </DataTypeDomain>
        <InputArrayDomain name="grain_scalars" attribute_type="point" number_of_components="1" />
        <Documentation>The grains of a snapshot (points with point data `id`).</Documentation>
      </InputProperty>
      <InputProperty name="Contacts" command="SetContactsConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources" />
          <Group name="filters" />
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkDataSet" />
        </DataTypeDomain>
        <InputArrayDomain name="contact_scalars" attribute_type="cell" number_of_components="1" />
        <InputArrayDomain name="contact_vectors" attribute_type="cell" number_of_components="3" />
        <Documentation>The contacts of the same snapshot (one cell per contact).</Documentation>
      </InputProperty>
      <IntVectorProperty name="WindowCount" command="SetWindowCount" number_of_elements="3"
                         default_values="4 4 4">
        <IntRangeDomain name="range" min="1 1 1" />
        <Documentation>Windows along x, y and z.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="Overlap" command="SetOverlap" number_of_elements="1"
                            default_values="0">
        <DoubleRangeDomain name="range" min="0" max="0.95" />
        <Documentation>Fraction of a window shared with its neighbour, along the axes whose
        WindowSize is 0.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="WindowSize" command="SetWindowSize" number_of_elements="3"
                            default_values="0 0 0">
        <DoubleRangeDomain name="range" min="0 0 0" />
        <Documentation>Window size along x, y, z (m); 0 takes it from Overlap. The windows
        still span Bounds, first to last.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="Bounds" command="SetBounds" number_of_elements="6"
                            default_values="0 1 0 1 0 1">
        <BoundsDomain name="bounds" mode="normal" default_mode="min,max,min,max,min,max">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </BoundsDomain>
        <Documentation>The region the windows cover (m); starts on the grains' bounds.</Documentation>
      </DoubleVectorProperty>
      <StringVectorProperty name="GrainIdArray" command="SetGrainIdArrayName" number_of_elements="1"
                            default_values="id" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="grain_scalars">
          <RequiredProperties>
            <Property name="Input" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Grain id (point data of the grains).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="FirstGrainArray" command="SetFirstGrainArrayName" number_of_elements="1"
                            default_values="id_i" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_scalars">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Id of a contact's first grain.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="SecondGrainArray" command="SetSecondGrainArrayName" number_of_elements="1"
                            default_values="id_j" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_scalars">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Id of a contact's second grain (-1 for a wall contact).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="WallArray" command="SetWallArrayName" number_of_elements="1"
                            default_values="wall" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_scalars">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Wall index of a contact, -1 between two grains.</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="ContactPointArray" command="SetContactPointArrayName" number_of_elements="1"
                            default_values="contact_point" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_vectors">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Contact point (m).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="BranchArray" command="SetBranchArrayName" number_of_elements="1"
                            default_values="branch" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_vectors">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Branch vector x_j - x_i, or grain centre to contact point for a wall contact (m).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="NormalForceArray" command="SetNormalForceArrayName" number_of_elements="1"
                            default_values="normal_force" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_vectors">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Elastic normal force i exerts on j (N).</Documentation>
      </StringVectorProperty>
      <StringVectorProperty name="TangentialForceArray" command="SetTangentialForceArrayName" number_of_elements="1"
                            default_values="tangential_force" panel_visibility="advanced">
        <ArrayListDomain name="array_list" input_domain_name="contact_vectors">
          <RequiredProperties>
            <Property name="Contacts" function="Input" />
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>Friction force i exerts on j (N).</Documentation>
      </StringVectorProperty>
      <Hints>
        <ShowInMenu category="Quicksand" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
