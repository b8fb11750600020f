<ServerManagerConfiguration>
  <!-- The recoloured image of a RAF, in ParaView: new colours and opacities without the
       volume. RAFSourceProxy (vtkSMRAFSourceProxy) picks the colour map (TransferFunctionMode)
       and shows the output with its own colours (Map Scalars off). -->
  <ProxyGroup name="filters">
    <RAFSourceProxy name="RAFRecolor"
                    class="vtkRAFRecolor"
                    label="Ray Attenuation Recolor">
      <Documentation
        short_help="Recolours a ray attenuation function: the image with new colours and opacities, without the volume."
        long_help="Computes I = sum_k C(k) F(k) + T B from a RAF image (the Ray Attenuation Function filter's output, or a RAF store opened with File &gt; Open), with C(k) the colour map at the centre of bin k, exactly as raf.reconstruct does. With opacity modulation, F and T are first modulated by one of raf.reconstruct's methods. The output holds the colours (shown as they are, not through a colour map).">
        Output point arrays: colors (unsigned char RGB, the shown scalars), reconstruction
        (float RGB) and the (modulated) transmittance. Changing the colour map recolours without
        the volume: at 512 x 512 pixels and 16 bins in a few milliseconds.
      </Documentation>

      <InputProperty name="Input" command="SetInputConnection">
        <ProxyGroupDomain name="groups">
          <Group name="sources"/>
          <Group name="filters"/>
        </ProxyGroupDomain>
        <DataTypeDomain name="input_type">
          <DataType value="vtkImageData"/>
        </DataTypeDomain>
        <Documentation>A RAF image: point arrays attenuation and transmittance (and depth_moment, optical_depth for the depth and consistent methods), field data raf_range; the RayAttenuation filter's output or a RAF store reader's (any time step and view).</Documentation>
      </InputProperty>

      <IntVectorProperty name="TransferFunctionMode"
                         label="Transfer Function Mode"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Color Map Editor"/>
          <Entry value="1" text="Preset"/>
          <Entry value="2" text="Explicit"/>
        </EnumerationDomain>
        <Documentation>Where the colours come from. Color Map Editor: the colour map ParaView keeps for the binned array (the input filter's Scalars, or ColorMapArrayName), the one the Color Map Editor edits when a view is coloured by it; editing it recolours. Without an array name, the Preset below. Preset: the named ParaView preset, rescaled to the bin range by default. Explicit: the LookupTable property as set from Python.</Documentation>
      </IntVectorProperty>

      <StringVectorProperty name="ColorMapArrayName"
                            number_of_elements="1" default_values="">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="TransferFunctionMode" value="0"/>
        </Hints>
        <Documentation>Array whose colour map to follow (Color Map Editor mode), e.g. the name the store records (raf info); empty: the input filter's Scalars.</Documentation>
      </StringVectorProperty>

      <StringVectorProperty name="Preset"
                            number_of_elements="1" default_values="Viridis (matplotlib)">
        <StringListDomain name="list">
          <String value="Viridis (matplotlib)"/>
          <String value="Cool to Warm"/>
          <String value="Inferno (matplotlib)"/>
          <String value="Plasma (matplotlib)"/>
          <String value="Black-Body Radiation"/>
          <String value="Blue Orange (divergent)"/>
          <String value="Rainbow Desaturated"/>
          <String value="Rainbow Uniform"/>
          <String value="Turbo"/>
          <String value="Jet"/>
          <String value="X Ray"/>
          <String value="Grayscale"/>
        </StringListDomain>
        <Documentation>Name of a ParaView colour map preset (any name of the preset dialog works from Python).</Documentation>
      </StringVectorProperty>

      <IntVectorProperty name="PresetRange"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Rescale to the bin range"/>
          <Entry value="1" text="Preset's own values"/>
        </EnumerationDomain>
        <Documentation>Rescale the preset to the RAF's bin range, as ParaView's preset dialog does, or keep the values it was written with.</Documentation>
      </IntVectorProperty>

      <ProxyProperty name="LookupTable" command="SetLookupTable" null_on_empty="1"
                     panel_visibility="never">
        <ProxyGroupDomain name="groups">
          <Group name="lookup_tables"/>
        </ProxyGroupDomain>
        <Documentation>The colour map C(v) (e.g. GetColorTransferFunction('RTData') in pvpython), evaluated at the bin centres as VTK evaluates it in its colour space. Set by the filter in the Color Map Editor and Preset modes; setting it selects Explicit.</Documentation>
      </ProxyProperty>

      <IntVectorProperty name="OpacityModulation" command="SetOpacityModulation"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="None"/>
          <Entry value="1" text="Per-bin factors"/>
          <Entry value="2" text="New opacity function"/>
        </EnumerationDomain>
        <Documentation>Change the opacity after the fact (contract section 9): none; one factor s_k &gt;= 0 per bin (alpha' = 1 - (1 - alpha)^s_k); or the factors that turn the RAF's own opacity into a new opacity function (the colour map's opacity function in Color Map Editor mode, the preset's otherwise).</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="BinOpacityScales"
                            label="Bin Opacity Scales"
                            command="AddBinOpacityScale"
                            clean_command="ClearBinOpacityScales"
                            repeat_command="1"
                            number_of_elements_per_command="1"
                            use_index="0"
                            number_of_elements="0">
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpacityModulation" value="1"/>
        </Hints>
        <Documentation>Per-bin opacity factors, bin 0 (lowest values) first: one for every bin, or a single one for all.</Documentation>
      </DoubleVectorProperty>

      <ProxyProperty name="OpacityFunction" command="SetOpacityFunction" null_on_empty="1"
                     panel_visibility="never">
        <ProxyGroupDomain name="groups">
          <Group name="piecewise_functions"/>
        </ProxyGroupDomain>
        <Documentation>The new opacity function (OpacityModulation 'New opacity function'), e.g. GetOpacityTransferFunction('RTData').</Documentation>
      </ProxyProperty>

      <IntVectorProperty name="Method" command="SetMethod"
                         number_of_elements="1" default_values="0">
        <EnumerationDomain name="enum">
          <Entry value="0" text="auto"/>
          <Entry value="1" text="layers"/>
          <Entry value="2" text="depth"/>
          <Entry value="3" text="consistent"/>
          <Entry value="4" text="layered"/>
        </EnumerationDomain>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                                   property="OpacityModulation" value="0" inverse="1"/>
        </Hints>
        <Documentation>The model of sample order used to modulate (raf.reconstruct's methods, docs/exploration.md): auto (the best the RAF's channels allow: layered when it has depth layers), layers (bins in scalar order; F and T only), depth (needs depth_moment), consistent (needs depth_moment and optical_depth), layered (each depth layer of a RAF computed with Depth Layers &gt; 1 modulated on its own, with the spread model when the layers carry optical_depth and the optical-depth moments, else with the best of the others, the layers composed exactly).</Documentation>
      </IntVectorProperty>

      <DoubleVectorProperty name="Background" command="SetBackground"
                            number_of_elements="3" default_values="0 0 0">
        <DoubleRangeDomain name="range" min="0 0 0" max="1 1 1"/>
        <Documentation>Background colour B (r, g, b in [0, 1]) seen through the transmittance.</Documentation>
      </DoubleVectorProperty>

      <Hints>
        <ShowInMenu category="Ray Attenuation"/>
        <RepresentationType view="RenderView" type="Slice"/>
      </Hints>
    </RAFSourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
